#pragma once
// The learned policy's inputs from one observation, computed as the trainer computes them from
// the dataset (offboard/learned/python/aeroact_learned/features.py; the tests compare both):
// the newest h frames of the service's history, each area-downsampled; s = [v, a, u_z]; the plan
// start relative to the observation; the instruction as vocabulary ids. No libtorch here.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "aeroact/observation/observation.hpp"

namespace aeroact::learned {

struct FeatureSpec {
  int history = 9, stride = 3;  // the model's h and stride (in actions)
  int downsample = 5, width = 64, height = 48;
  int max_tokens = 12;
  std::vector<std::string> vocabulary;  // id = index; 0 padding, 1 unknown
};

struct Inputs {
  std::vector<uint8_t> frames;  // history x height x width x 3
  std::array<float, 9> proprio{};
  std::array<float, 11> plan{};  // latency, dp (3), dyaw, v (3), a (3)
  std::vector<int64_t> tokens;   // max_tokens
};

// Lower-case words (runs of a-z) -> ids, unknown words 1, padded with 0 to max_tokens.
std::vector<int64_t> tokenize(const std::string& text, const std::vector<std::string>& vocabulary, int max_tokens);

// [latency, dp in the observation's yaw frame, plan yaw - observed yaw (wrapped), v and a in the
// plan start's yaw frame]; world-frame inputs.
std::array<float, 11> plan_features(double latency_s, const Eigen::Vector3d& obs_position, double obs_yaw,
                                    const Eigen::Vector3d& plan_position, double plan_yaw,
                                    const Eigen::Vector3d& plan_velocity, const Eigen::Vector3d& plan_acceleration);

// Throws std::invalid_argument naming what does not fit (too few frames, a frame of another
// size, a non-finite state).
Inputs inputs_of(const observation::Observation& obs, const FeatureSpec& spec);

}  // namespace aeroact::learned
