#include "aeroact/learned/features.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "aeroact/observation/pixels.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::learned {

std::vector<int64_t> tokenize(const std::string& text, const std::vector<std::string>& vocabulary, int max_tokens) {
  std::vector<int64_t> ids;
  std::string word;
  auto flush = [&] {
    if (word.empty()) return;
    int64_t id = 1;
    for (size_t i = 0; i < vocabulary.size(); ++i)
      if (vocabulary[i] == word) id = static_cast<int64_t>(i);
    if (static_cast<int>(ids.size()) < max_tokens) ids.push_back(id);
    word.clear();
  };
  for (char c : text) {
    const char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (l >= 'a' && l <= 'z')
      word += l;
    else
      flush();
  }
  flush();
  ids.resize(static_cast<size_t>(max_tokens), 0);
  return ids;
}

std::array<float, 11> plan_features(double latency_s, const Eigen::Vector3d& obs_position, double obs_yaw,
                                    const Eigen::Vector3d& plan_position, double plan_yaw,
                                    const Eigen::Vector3d& plan_velocity, const Eigen::Vector3d& plan_acceleration) {
  const Eigen::Vector3d dp = trajectory::yaw_rotation(obs_yaw).transpose() * (plan_position - obs_position);
  const auto r = trajectory::yaw_rotation(plan_yaw).transpose();
  const Eigen::Vector3d v = r * plan_velocity, a = r * plan_acceleration;
  return {static_cast<float>(latency_s),
          static_cast<float>(dp.x()),
          static_cast<float>(dp.y()),
          static_cast<float>(dp.z()),
          static_cast<float>(trajectory::wrap_angle(plan_yaw - obs_yaw)),
          static_cast<float>(v.x()),
          static_cast<float>(v.y()),
          static_cast<float>(v.z()),
          static_cast<float>(a.x()),
          static_cast<float>(a.y()),
          static_cast<float>(a.z())};
}

Inputs inputs_of(const observation::Observation& obs, const FeatureSpec& spec) {
  Inputs in;
  const int have = static_cast<int>(obs.frames.size());
  if (have < spec.history)
    throw std::invalid_argument("the observation has " + std::to_string(have) + " frames; the model needs " +
                                std::to_string(spec.history));
  const size_t frame_bytes = static_cast<size_t>(spec.width) * spec.height * 3;
  in.frames.reserve(frame_bytes * static_cast<size_t>(spec.history));
  for (int i = have - spec.history; i < have; ++i) {  // the newest h, oldest first
    const auto& f = obs.frames[static_cast<size_t>(i)];
    if (!f || f->width != spec.width * spec.downsample || f->height != spec.height * spec.downsample)
      throw std::invalid_argument("frame " + std::to_string(i) + " is " + (f ? std::to_string(f->width) : "0") + "x" +
                                  (f ? std::to_string(f->height) : "0") + ", the model takes " +
                                  std::to_string(spec.width * spec.downsample) + "x" +
                                  std::to_string(spec.height * spec.downsample));
    const auto small = observation::area_downsample(f->rgb, f->width, f->height, spec.downsample);
    in.frames.insert(in.frames.end(), small.begin(), small.end());
  }
  const auto& s = obs.state;
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(s.proprioception[static_cast<size_t>(i)]))
      throw std::invalid_argument("proprioception element " + std::to_string(i) + " is not finite");
    in.proprio[static_cast<size_t>(i)] = static_cast<float>(s.proprioception[static_cast<size_t>(i)]);
  }
  const double obs_yaw = trajectory::heading_of(s.orientation.toRotationMatrix());
  if (obs.plan.valid) {
    const double latency = static_cast<double>(obs.plan.t_exec_ns - obs.t_obs_ns) * 1e-9;
    in.plan = plan_features(latency, s.position, obs_yaw, obs.plan.position, obs.plan.yaw, obs.plan.velocity,
                            obs.plan.acceleration);
  } else {  // planned from the observed state itself
    in.plan = plan_features(0, s.position, obs_yaw, s.position, obs_yaw, s.velocity, s.acceleration);
  }
  for (float x : in.plan)
    if (!std::isfinite(x)) throw std::invalid_argument("the plan start is not finite");
  in.tokens = tokenize(obs.instruction, spec.vocabulary, spec.max_tokens);
  return in;
}

}  // namespace aeroact::learned
