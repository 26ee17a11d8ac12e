#include "aeroact/trajectory/chunk.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aeroact::trajectory {

bool YawRule::parse_mode(const std::string& text, Mode& out) {
  if (text == "hold")
    out = Mode::Hold;
  else if (text == "velocity")
    out = Mode::Velocity;
  else if (text == "endpoint")
    out = Mode::Endpoint;
  else
    return false;
  return true;
}

double YawRule::next_yaw(double yaw, const Vec3& velocity, const Vec3& position, const Vec3& endpoint_world,
                         double dt) const {
  double target = yaw;
  if (mode == Mode::Velocity && std::hypot(velocity.x(), velocity.y()) >= min_speed) {
    target = std::atan2(velocity.y(), velocity.x());
  } else if (mode == Mode::Endpoint) {
    const Vec3 d = endpoint_world - position;
    if (std::hypot(d.x(), d.y()) >= min_distance) target = std::atan2(d.y(), d.x());
  }
  const double step = std::clamp(wrap_angle(target - yaw), -max_rate * dt, max_rate * dt);
  return yaw + step;  // unwrapped: continuous across +-pi
}

KinematicSample Segment::world(double tau) const {
  const KinematicSample l = local.sample(tau);
  const LocalFrame f = anchor.frame();
  KinematicSample w;
  w.p = f.point_to_world(l.p);
  w.v = f.vector_to_world(l.v);
  w.a = f.vector_to_world(l.a);
  w.j = f.vector_to_world(l.j);
  w.s = f.vector_to_world(l.s);
  return w;
}

Vec3 Segment::endpoint_world() const {
  return world(local.duration).p;
}

namespace {
void check_spec(const ChunkSpec& spec, size_t actions) {
  if (!(spec.t_data > 0) || !(spec.segment_duration >= spec.t_data)) {
    throw std::invalid_argument("chunk spec: need 0 < t_data <= segment_duration");
  }
  if (actions == 0) throw std::invalid_argument("chunk: no actions");
}
}  // namespace

namespace {
// The chaining step both the decoder and the encoder take: segment k from its anchor, its yaw
// ramp, and anchor k+1 (the state it reaches after t_data, the yaw the rule gives there).
Segment chain_segment(const Anchor& anchor, const Action& action, const ChunkSpec& spec, const YawRule& yaw, size_t k,
                      Anchor& next_anchor) {
  Segment seg{anchor, local_segment(anchor, action, spec.segment_duration), 0};
  const KinematicSample next = seg.world(spec.t_data);
  const double next_yaw = yaw.next_yaw(anchor.yaw, next.v, next.p, seg.endpoint_world(), spec.t_data);
  seg.yaw_rate = (next_yaw - anchor.yaw) / spec.t_data;
  next_anchor = Anchor{static_cast<double>(k + 1) * spec.t_data, next.p, next.v, next.a, next_yaw};
  return seg;
}
}  // namespace

ChunkReference ChunkReference::chained(const std::vector<Action>& actions, const Anchor& start, const ChunkSpec& spec,
                                       const YawRule& yaw) {
  check_spec(spec, actions.size());
  ChunkReference ref;
  ref.spec_ = spec;
  Anchor anchor = start;
  anchor.t = 0;
  for (size_t k = 0; k < actions.size(); ++k) {
    Anchor next;
    ref.segments_.push_back(chain_segment(anchor, actions[k], spec, yaw, k, next));
    anchor = next;
  }
  return ref;
}

ChunkReference ChunkReference::anchored(const std::vector<Action>& actions, const std::vector<Anchor>& anchors,
                                        const ChunkSpec& spec) {
  check_spec(spec, actions.size());
  if (anchors.size() != actions.size()) throw std::invalid_argument("chunk: need one anchor per action");
  ChunkReference ref;
  ref.spec_ = spec;
  for (size_t k = 0; k < actions.size(); ++k) {
    Segment seg{anchors[k], local_segment(anchors[k], actions[k], spec.segment_duration), 0};
    if (k + 1 < anchors.size()) seg.yaw_rate = (anchors[k + 1].yaw - anchors[k].yaw) / spec.t_data;
    ref.segments_.push_back(seg);
  }
  return ref;
}

ReferenceSample ChunkReference::sample(double t) const {
  ReferenceSample out;
  out.t = t;
  const double window = spec_.t_data;
  long k = static_cast<long>(std::floor(t / window + 1e-9));
  k = std::clamp<long>(k, 0, static_cast<long>(segments_.size()) - 1);
  const Segment& seg = segments_[static_cast<size_t>(k)];
  double tau = t - seg.anchor.t;
  if (tau < 0) {
    tau = 0;
    out.extrapolated = true;
  }
  if (tau > seg.local.duration) {
    tau = seg.local.duration;
    out.extrapolated = true;
  }
  out.segment = static_cast<size_t>(k);
  out.kin = seg.world(tau);
  const double ramp = std::min(tau, window);  // yaw ramps over the executed window only
  out.yaw = seg.anchor.yaw + seg.yaw_rate * ramp;
  out.yaw_rate = tau < window ? seg.yaw_rate : 0.0;
  if (out.extrapolated) {  // a held boundary state: nothing changes there
    out.kin.j.setZero();
    out.kin.s.setZero();
    out.yaw_rate = 0;
  }
  return out;
}

std::vector<Action> encode_chunk(const Trajectory& trajectory, const Anchor& start, const ChunkSpec& spec,
                                 const YawRule& yaw) {
  check_spec(spec, spec.num_actions);
  std::vector<Action> out;
  Anchor anchor = start;
  anchor.t = 0;
  for (size_t k = 0; k < spec.num_actions; ++k) {
    const TrajectoryPoint e = trajectory(static_cast<double>(k) * spec.t_data + spec.segment_duration);
    out.push_back(label_action(anchor, e.p, e.v, e.a));
    Anchor next;
    chain_segment(anchor, out.back(), spec, yaw, k, next);
    anchor = next;
  }
  return out;
}

std::vector<Action> encode_chunk(const Trajectory& trajectory, const ChunkSpec& spec, const YawRule& yaw) {
  const TrajectoryPoint s = trajectory(0);
  return encode_chunk(trajectory, Anchor{0, s.p, s.v, s.a, s.yaw}, spec, yaw);
}

}  // namespace aeroact::trajectory
