// Fuzz target: a model worker's reply as the inference service takes it (worker protocol,
// Protobuf over ZeroMQ): decoded and checked for request id 7 and a 24 x 9 chunk. Refused with
// ModelError, or a chunk of that shape with finite values; nothing else (trap).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "aeroact/worker/client.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const aeroact::worker::WorkerSettings settings;
  try {
    const auto chunk = aeroact::worker::decode_array_reply(std::span(data, size), 7, settings);
    if (chunk.rows() != settings.num_actions || chunk.cols() != settings.action_dim || !chunk.allFinite())
      __builtin_trap();
  } catch (const aeroact::model::ModelError&) {
  }
  return 0;
}
