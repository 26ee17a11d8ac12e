#include "aeroact/fc/betaflight.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "aeroact/config/params.hpp"

namespace aeroact::fc {

BetaflightRcSettings BetaflightRcSettings::from_config(const config::Config& cfg) {
  BetaflightRcSettings out;
  const std::string prefix = "fc.msp.rc.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/fc/betaflight.params"
#undef AEROACT_PARAM
  try {
    BetaflightRc check(out);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError("config section 'fc.msp.rc': " + std::string(e.what()));
  }
  return out;
}

BetaflightRc::BetaflightRc(BetaflightRcSettings settings) : s_(std::move(settings)) {
  const std::string letters = "AETR";
  if (s_.channel_map.size() != 4)
    throw std::invalid_argument("channel_map '" + s_.channel_map + "': four letters of AETR");
  for (int axis = 0; axis < 4; ++axis) {
    const auto at = s_.channel_map.find(letters[static_cast<size_t>(axis)]);
    if (at == std::string::npos || s_.channel_map.find(letters[static_cast<size_t>(axis)], at + 1) != std::string::npos)
      throw std::invalid_argument("channel_map '" + s_.channel_map + "': each of A, E, T, R once");
    index_[axis] = static_cast<int>(at);
  }
  if (s_.arm_channel > s_.channels) throw std::invalid_argument("arm_channel beyond channels");
  if (s_.failsafe_channel > s_.channels) throw std::invalid_argument("failsafe_channel beyond channels");
  if (s_.failsafe_channel > 0 && (s_.failsafe_channel < 5 || s_.failsafe_channel == s_.arm_channel))
    throw std::invalid_argument("failsafe_channel must be an AUX channel (5+) other than the arm switch");
}

uint16_t BetaflightRc::stick(double x) const {
  x = std::clamp(std::isfinite(x) ? x : 0.0, -1.0, 1.0);
  const double mid = 0.5 * (s_.stick_min_us + s_.stick_max_us), half = 0.5 * (s_.stick_max_us - s_.stick_min_us);
  return static_cast<uint16_t>(std::lround(mid + half * x));
}

std::vector<uint16_t> BetaflightRc::fly(const Vec3& w, double throttle) const {
  std::vector<uint16_t> ch(static_cast<size_t>(s_.channels), static_cast<uint16_t>(s_.idle_us));
  const double to_dps = 180.0 / M_PI;
  ch[static_cast<size_t>(index_[0])] = stick(w.x() * to_dps / s_.max_rate_dps.x());
  ch[static_cast<size_t>(index_[1])] = stick(w.y() * to_dps / s_.max_rate_dps.y());
  ch[static_cast<size_t>(index_[3])] = stick(-w.z() * to_dps / s_.max_rate_dps.z());
  const double t = std::clamp(std::isfinite(throttle) ? throttle : 0.0, 0.0, 1.0);
  ch[static_cast<size_t>(index_[2])] =
      static_cast<uint16_t>(std::lround(s_.stick_min_us + t * (s_.stick_max_us - s_.stick_min_us)));
  ch[static_cast<size_t>(s_.arm_channel - 1)] = static_cast<uint16_t>(s_.arm_us);
  return ch;
}

std::vector<uint16_t> BetaflightRc::disarmed() const {
  auto ch = fly(Vec3::Zero(), 0.0);
  ch[static_cast<size_t>(s_.arm_channel - 1)] = static_cast<uint16_t>(s_.disarm_us);
  return ch;
}

std::vector<uint16_t> BetaflightRc::failsafe() const {
  if (!has_failsafe_switch()) return disarmed();
  auto ch = fly(Vec3::Zero(), 0.0);
  ch[static_cast<size_t>(s_.failsafe_channel - 1)] = static_cast<uint16_t>(s_.failsafe_us);
  return ch;
}

BetaflightRc::Decoded BetaflightRc::decode(const std::vector<uint16_t>& ch) const {
  if (ch.size() < static_cast<size_t>(s_.channels)) throw std::invalid_argument("too few channels");
  const double mid = 0.5 * (s_.stick_min_us + s_.stick_max_us), half = 0.5 * (s_.stick_max_us - s_.stick_min_us);
  const double to_rad = M_PI / 180.0;
  auto x = [&](int axis) { return (ch[static_cast<size_t>(index_[axis])] - mid) / half; };
  Decoded d;
  d.body_rates = Vec3(x(0) * s_.max_rate_dps.x() * to_rad, x(1) * s_.max_rate_dps.y() * to_rad,
                      -x(3) * s_.max_rate_dps.z() * to_rad);
  d.throttle = (ch[static_cast<size_t>(index_[2])] - s_.stick_min_us) / (2 * half);
  d.armed = std::abs(ch[static_cast<size_t>(s_.arm_channel - 1)] - s_.arm_us) <
            std::abs(ch[static_cast<size_t>(s_.arm_channel - 1)] - s_.disarm_us);
  return d;
}

}  // namespace aeroact::fc
