#include "aeroact/trajectory/action.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aeroact::trajectory {

Action Action::from_vector(const Vec9& a) {
  Action x;
  x.r = a[0];
  x.theta = a[1];
  x.psi = a[2];
  x.v_end = a.segment<3>(3);
  x.a_end = a.segment<3>(6);
  return x;
}

Vec9 Action::to_vector() const {
  Vec9 a;
  a << r, theta, psi, v_end, a_end;
  return a;
}

Vec3 Action::endpoint() const {
  return {r * std::cos(theta) * std::cos(psi), r * std::cos(theta) * std::sin(psi), -r * std::sin(theta)};
}

Action Action::from_endpoint(const Vec3& p, const Vec3& v, const Vec3& a) {
  Action x;
  x.r = p.norm();
  if (x.r > 0) {
    x.theta = std::asin(std::clamp(-p.z() / x.r, -1.0, 1.0));
    x.psi = std::hypot(p.x(), p.y()) > 0 ? std::atan2(p.y(), p.x()) : 0.0;
  }
  x.v_end = v;
  x.a_end = a;
  return x;
}

Quintic3D local_segment(const Anchor& anchor, const Action& action, double T) {
  const LocalFrame f = anchor.frame();
  return Quintic3D::from_boundary(Vec3::Zero(), f.vector_to_local(anchor.v), f.vector_to_local(anchor.a),
                                  action.endpoint(), action.v_end, action.a_end, T);
}

Action label_action(const Anchor& anchor, const Vec3& end_p, const Vec3& end_v, const Vec3& end_a) {
  const LocalFrame f = anchor.frame();
  return Action::from_endpoint(f.point_to_local(end_p), f.vector_to_local(end_v), f.vector_to_local(end_a));
}

std::vector<Action> actions_from_rows(std::span<const float> values) {
  if (values.size() % 9 != 0) throw std::invalid_argument("action rows: size is not a multiple of 9");
  std::vector<Action> out;
  for (size_t k = 0; k < values.size() / 9; ++k) {
    Vec9 a;
    for (int i = 0; i < 9; ++i) a[i] = values[k * 9 + static_cast<size_t>(i)];
    out.push_back(Action::from_vector(a));
  }
  return out;
}

std::vector<float> actions_to_rows(const std::vector<Action>& actions) {
  std::vector<float> out;
  out.reserve(actions.size() * 9);
  for (const auto& a : actions) {
    Vec9 v = a.to_vector();
    for (int i = 0; i < 9; ++i) out.push_back(static_cast<float>(v[i]));
  }
  return out;
}

}  // namespace aeroact::trajectory
