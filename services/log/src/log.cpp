#include "aeroact/log/log.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace aeroact::log {
namespace {

Level initial_level() {
  Level lvl = Level::Info;
  if (const char* env = std::getenv("AEROACT_LOG_LEVEL")) parse_level(env, lvl);
  return lvl;
}

std::atomic<Level>& current() {
  static std::atomic<Level> lvl{initial_level()};
  return lvl;
}

const char* name(Level lvl) {
  switch (lvl) {
    case Level::Debug:
      return "DEBUG";
    case Level::Info:
      return "INFO";
    case Level::Warn:
      return "WARN";
    case Level::Error:
      return "ERROR";
  }
  return "?";
}

}  // namespace

void set_level(Level lvl) {
  current().store(lvl);
}
Level level() {
  return current().load(std::memory_order_relaxed);
}

bool parse_level(std::string_view text, Level& out) {
  if (text == "debug")
    out = Level::Debug;
  else if (text == "info")
    out = Level::Info;
  else if (text == "warn")
    out = Level::Warn;
  else if (text == "error")
    out = Level::Error;
  else
    return false;
  return true;
}

void write(Level lvl, std::string_view component, std::string_view text) {
  auto now = std::chrono::system_clock::now();
  std::time_t secs = std::chrono::system_clock::to_time_t(now);
  auto micros = std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count() % 1000000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &tm);
  std::string line;
  line.reserve(text.size() + component.size() + 40);
  char head[64];
  std::snprintf(head, sizeof head, "%s.%06lld %-5s [", stamp, static_cast<long long>(micros), name(lvl));
  line += head;
  line += component;
  line += "] ";
  line += text;
  line += '\n';
  // One write(2) per line: lines from several threads or processes never interleave.
  ssize_t ignored = ::write(STDERR_FILENO, line.data(), line.size());
  (void)ignored;
}

}  // namespace aeroact::log
