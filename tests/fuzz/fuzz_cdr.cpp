// Fuzz target: the CDR decoder of every message type. The first byte picks the type, the rest is
// the payload as it would arrive from the wire. A payload is refused with a reason or decoded;
// what decodes re-encodes to bytes that decode to the same message (trap otherwise).
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>

#include "aeroact/msg/all.hpp"
#include "aeroact/transport/cdr.hpp"

namespace {

template <class T>
void check(std::span<const uint8_t> payload) {
  T msg;
  if (!aeroact::transport::deserialize(payload, msg).empty()) return;
  const auto again = aeroact::transport::serialize(msg);
  T back;
  if (!aeroact::transport::deserialize(again, back).empty()) __builtin_trap();
  if (aeroact::transport::serialize(back) != again) __builtin_trap();
}

template <size_t... I>
void dispatch(size_t which, std::span<const uint8_t> payload, std::index_sequence<I...>) {
  ((which == I ? check<std::tuple_element_t<I, aeroact::msg::AllMessageTypes>>(payload) : void()), ...);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  constexpr size_t n = std::tuple_size_v<aeroact::msg::AllMessageTypes>;
  dispatch(data[0] % n, std::span(data + 1, size - 1), std::make_index_sequence<n>{});
  return 0;
}
