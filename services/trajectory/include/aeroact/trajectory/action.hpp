#pragma once
// One action a = [r, theta, psi, v_end (3), a_end (3)]: the endpoint of a local quintic segment
// of duration T, expressed in the yaw-aligned local frame of the state the segment starts from.
//   p_end = (r cos(theta) cos(psi), r cos(theta) sin(psi), -r sin(theta))
#include <span>
#include <vector>

#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/quintic.hpp"

namespace aeroact::trajectory {

struct Action {
  double r = 0, theta = 0, psi = 0;
  Vec3 v_end = Vec3::Zero();
  Vec3 a_end = Vec3::Zero();

  static Action from_vector(const Vec9& a);
  Vec9 to_vector() const;
  Vec3 endpoint() const;  // local frame
  // Inverse of endpoint(): r >= 0, theta in [-pi/2, pi/2], psi in (-pi, pi]; r = 0 gives 0 angles.
  static Action from_endpoint(const Vec3& p_end_local, const Vec3& v_end_local, const Vec3& a_end_local);
  // The same segment with r >= 0, theta in [-pi/2, pi/2], psi in (-pi, pi]: a sampled action just
  // past a range end (psi = 3.145, r = -0.003 near rest) names the endpoint it would anyway.
  Action canonical() const { return from_endpoint(endpoint(), v_end, a_end); }
};

// Where a segment starts: a world-frame state and the yaw that fixes its local frame.
struct Anchor {
  double t = 0;  // seconds after the chunk's t_obs
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  double yaw = 0;
  LocalFrame frame() const { return {p, yaw}; }
};

// The local quintic from (0, R^T v, R^T a) at the anchor to the action's endpoint after T.
Quintic3D local_segment(const Anchor& anchor, const Action& action, double T);

// The action whose segment from `anchor` ends, after T, in the world-frame state `end`
// (position, velocity, acceleration): the label a trajectory gives in hindsight.
Action label_action(const Anchor& anchor, const Vec3& end_p, const Vec3& end_v, const Vec3& end_a);

// Rows of 9 values (the ActionChunk wire layout) <-> actions.
std::vector<Action> actions_from_rows(std::span<const float> values);
std::vector<float> actions_to_rows(const std::vector<Action>& actions);

}  // namespace aeroact::trajectory
