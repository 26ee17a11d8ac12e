#pragma once
// Line-oriented logging to stderr: "<wall time> <LEVEL> [<component>] <text>".
// One line per call, written atomically, so that logs of processes and threads interleave cleanly.
#include <sstream>
#include <string>
#include <string_view>

namespace aeroact::log {

enum class Level { Debug = 0, Info = 1, Warn = 2, Error = 3 };

// Lines below this level are dropped. Defaults to Info; AEROACT_LOG_LEVEL=debug|info|warn|error.
void set_level(Level level);
Level level();
bool parse_level(std::string_view text, Level& out);

void write(Level level, std::string_view component, std::string_view text);

template <class... Args>
void emit(Level lvl, std::string_view component, const Args&... args) {
  if (lvl < level()) return;
  std::ostringstream s;
  (s << ... << args);
  write(lvl, component, s.str());
}
template <class... Args>
void debug(std::string_view c, const Args&... a) {
  emit(Level::Debug, c, a...);
}
template <class... Args>
void info(std::string_view c, const Args&... a) {
  emit(Level::Info, c, a...);
}
template <class... Args>
void warn(std::string_view c, const Args&... a) {
  emit(Level::Warn, c, a...);
}
template <class... Args>
void error(std::string_view c, const Args&... a) {
  emit(Level::Error, c, a...);
}

}  // namespace aeroact::log
