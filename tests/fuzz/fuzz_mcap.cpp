// Fuzz target: our MCAP reader (recordings may be cut by a crash, or not ours). Any input is read
// to what it holds or refused with an McapError; nothing else may escape, crash or hang.
#include <cstddef>
#include <cstdint>
#include <span>

#include "aeroact/recording/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto file = aeroact::recording::parse_mcap(std::span(data, size), "input");
    for (const auto& m : file.messages)
      if (!file.channels.count(m.channel_id)) __builtin_trap();  // a message on an undeclared channel
  } catch (const aeroact::recording::McapError&) {
  }
  return 0;
}
