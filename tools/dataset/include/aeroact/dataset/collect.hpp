#pragma once
// Demonstrations for a learned policy: the privileged expert flies a seeded episode through the
// stack's own libraries (the batch closed loop of aeroact/eval/mission_eval.hpp: the sampler,
// the hand-off, the OM-MPC), with the camera rendered, perturbed for state diversity, and each
// step (one per camera frame, t_data apart) is recorded with the frame, the state, the
// proprioception and the chunk label computed from the trajectory really flown after it by the
// trajectory core's inverse labelling (trajectory::encode_chunk), not from the expert's intent.
// Written to HDF5 in robomimic's layout (hdf5_layout below).
#include <cstdint>
#include <string>
#include <vector>

#include "aeroact/dataset/hdf5.hpp"
#include "aeroact/eval/mission_eval.hpp"
#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::dataset {

// One episode to collect: which scenario, seed, and how it is varied.
struct EpisodePlan {
  std::string scenario_file;
  uint64_t seed = 1;
  std::string target;       // search: the object to fly to ("" the scenario's)
  std::string instruction;  // the phrasing used ("" the scenario's)
  double rate_hz = 2;       // the expert's inference rate
  double latency_s = 0.184;
  trajectory::Vec3 start_offset = trajectory::Vec3::Zero();
  double start_yaw_offset = 0;
  double chunk_noise = 0.3, chunk_noise_std = 0.1;
  // DAgger (CollectSettings::model set): the model flies until this episode time, then the expert
  // takes over; the steps before (perturbed) give no label, the expert's recovery does.
  double expert_from_s = -1;
};

struct FlownTick {
  double t = 0;
  trajectory::Vec3 p, v, a;
  double yaw = 0;  // heading of body x, unwrapped along the flight
};

struct EpisodeRecord {
  EpisodePlan plan;
  std::string task, instruction, target, scenario;
  eval::EpisodeOutcome outcome;
  // Per step (one per camera frame), all of equal length n:
  std::vector<double> t;                   // episode time
  std::vector<std::vector<uint8_t>> jpeg;  // the camera frame as published
  std::vector<uint8_t> image;              // n x small_h x small_w x 3 (area_downsample)
  int small_width = 0, small_height = 0;
  std::vector<double> position, velocity, acceleration, orientation, yaw,
      proprioception;              // n x 3, 3, 3, 4 (w x y z), 1, 9
  std::vector<uint8_t> perturbed;  // a perturbed chunk was flown at this step
  // Privileged, for auxiliary losses only: the target's world position (n x 3) and its image
  // position (n x 3: in view 0 / 1, x, y in -1 .. 1; 0, 0 when out of view).
  std::vector<double> target_position, target_image;
  std::vector<float> actions;    // n x p x 9 labels
  std::vector<FlownTick> flown;  // the whole flight at the control rate
  size_t steps() const { return t.size(); }
};

struct CollectSettings {
  int downsample = 5;
  trajectory::ChunkSpec spec;
  trajectory::YawRule yaw;              // the decoder's (trajectory.yaw_rule)
  model::ActionModel* model = nullptr;  // DAgger: what flies before EpisodePlan::expert_from_s
};

// The label of the step at time t0: the chunk whose chained decoding from the flown state at t0
// follows the flown trajectory (encode_chunk). Needs the flight up to t0 + (p - 1) t_data + T.
std::vector<trajectory::Action> label_from_flight(const std::vector<FlownTick>& flown, double t0,
                                                  const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw);

// Flies one episode and keeps the steps that have a full label window (the last
// (p - 1) t_data + T seconds of a flight have none).
EpisodeRecord collect_episode(const config::Config& cfg, const EpisodePlan& plan, const CollectSettings& settings);

// robomimic's layout: /data (attrs total, env_args JSON, the format's constants) with one group
// per episode, data/demo_<k>: attrs num_samples and the episode's metadata, obs/<key> per step
// (camera_jpeg vlen uint8, camera_rgb N x H x W x 3 uint8, position, velocity, acceleration,
// orientation (w x y z), yaw, proprio, t, perturbed, and the privileged target_position /
// target_image) and actions N x p x 9 (float32).
// A demo is written under a temporary name and renamed when complete, so an interrupted run
// leaves no half episode behind (resume deletes any).
void write_episode(const File& file, int index, const EpisodeRecord& record);
// The /data group's attributes (once, at creation; total updated by finish_dataset).
void start_dataset(const File& file, const CollectSettings& settings, const std::string& env_args_json);
void finish_dataset(const File& file);

}  // namespace aeroact::dataset
