#pragma once
// Geometric tracking controller on SE(3) (Lee, Leok and McClamroch, CDC 2010) in the form a
// rate-mode flight controller takes: collective thrust and body rates. The desired thrust
// direction comes from PD feedback on position and velocity plus the reference acceleration;
// body rates are the flatness feedforward of the reference plus proportional feedback on the
// attitude error e_R = 1/2 vee(R_d^T R - R^T R_d). It is the tracker's baseline and its fallback.
#include "aeroact/trajectory/flatness.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::control {

using trajectory::Mat3;
using trajectory::Vec3;

// control.geometric, declared in geometric.params (defaults, bounds, units); loaded by
// aeroact/control/config.hpp.
struct GeometricGains {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/control/geometric.params"
#undef AEROACT_PARAM
};

struct MeasuredState {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
  Mat3 R = Mat3::Identity();  // body -> world
  Vec3 w = Vec3::Zero();      // body rates
};

struct RateSetpoint {
  double collective_thrust_n = 0;
  Vec3 body_rates = Vec3::Zero();
  Mat3 R_desired = Mat3::Identity();
  double attitude_error_rad = 0;
};

class GeometricController {
 public:
  GeometricController(GeometricGains gains, double mass, double gravity);
  RateSetpoint compute(const trajectory::FlatOutput& reference, const MeasuredState& state) const;
  const GeometricGains& gains() const { return gains_; }

 private:
  GeometricGains gains_;
  double mass_, gravity_;
};

}  // namespace aeroact::control
