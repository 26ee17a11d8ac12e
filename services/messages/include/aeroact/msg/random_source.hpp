#pragma once
// Deterministic random content for generated message fillers (tests and benchmarks only).
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>

namespace aeroact::msg {

class RandomSource {
 public:
  explicit RandomSource(uint64_t seed) : engine_(seed) {}

  template <class T>
  T value() {
    if constexpr (std::is_same_v<T, bool>) {
      return (engine_() & 1U) != 0;
    } else if constexpr (std::is_floating_point_v<T>) {
      return std::uniform_real_distribution<T>(T(-1000), T(1000))(engine_);
    } else if constexpr (std::is_same_v<T, char>) {
      return static_cast<char>('a' + engine_() % 26);
    } else {
      return static_cast<T>(engine_());
    }
  }

  // Length of a sequence: bytes get longer runs so that payload framing is exercised.
  size_t length(size_t bound, bool byte_sequence) {
    size_t max = byte_sequence ? 200 : 5;
    if (bound != 0 && bound < max) max = bound;
    return static_cast<size_t>(engine_() % (max + 1));
  }

  std::string text() {
    std::string s(engine_() % 17, ' ');
    for (auto& c : s) c = static_cast<char>(' ' + engine_() % 95);
    return s;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace aeroact::msg
