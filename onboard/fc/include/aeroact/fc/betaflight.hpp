#pragma once
// fc/command as Betaflight RC channels (betaflight.params states the Betaflight settings the
// mapping assumes). Sticks are Betaflight's: roll right, pitch forward (nose down) and yaw right
// (clockwise from above) are high; our body rates are FLU (x forward, y left, z up), so
// roll = +wx, pitch = +wy (a positive rate about y-left lowers the nose), yaw = -wz.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace aeroact::config {
class Config;
}

namespace aeroact::fc {

using Vec3 = Eigen::Vector3d;

struct BetaflightRcSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/fc/betaflight.params"
#undef AEROACT_PARAM
  static BetaflightRcSettings from_config(const config::Config& cfg);  // fc.msp.rc; checks the map
};

class BetaflightRc {
 public:
  explicit BetaflightRc(BetaflightRcSettings settings);  // throws std::invalid_argument on a bad map
  // Channel values (us) for body rates (rad/s, FLU) and a throttle in [0, 1], armed.
  std::vector<uint16_t> fly(const Vec3& body_rates, double throttle) const;
  // Throttle cut, sticks centred, the arm switch off: what goes out when commands are stale,
  // on a kill and at shutdown (Betaflight disarms on the switch at once).
  std::vector<uint16_t> disarmed() const;
  // The safety monitor's fc_failsafe: still armed, sticks centred, throttle low, Betaflight's
  // FAILSAFE switch on, so its own failsafe procedure (failsafe_switch_mode = STAGE2) flies.
  // Without a failsafe channel, disarmed().
  std::vector<uint16_t> failsafe() const;
  bool has_failsafe_switch() const { return s_.failsafe_channel > 0; }
  // The inverse of fly() for one channel set: {rates (rad/s, FLU), throttle, armed}.
  struct Decoded {
    Vec3 body_rates;
    double throttle;
    bool armed;
  };
  Decoded decode(const std::vector<uint16_t>& channels) const;
  const BetaflightRcSettings& settings() const { return s_; }

 private:
  uint16_t stick(double x) const;  // x in [-1, 1]
  BetaflightRcSettings s_;
  int index_[4];  // channel index of roll, pitch, throttle, yaw
};

}  // namespace aeroact::fc
