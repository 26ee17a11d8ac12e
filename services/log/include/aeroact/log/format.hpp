#pragma once
// Small formatting helpers for messages that name a quantity.
#include <cstdio>
#include <string>

namespace aeroact::log {

// "0.125 s": a duration or time in refusal and log messages, millisecond resolution.
inline std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

}  // namespace aeroact::log
