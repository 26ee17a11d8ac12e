#pragma once
// Batch evaluation of the flight stack's libraries in one process, without DDS: the simulator,
// the inference engine (sampler + guidance) serving the privileged expert, chunks delivered
// after a fixed latency (executed against t_obs, or - compensation off - as if observed on
// arrival), and the tracker (hand-off + OM-MPC) flying the simulator on ground-truth state.
// One episode per (cell, seed); the paper's metrics plus the reference's discontinuity at chunk
// switches (peak jump in acceleration and jerk).
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "aeroact/observation/observation.hpp"
#include "aeroact/sampler/flow.hpp"
#include "aeroact/sim/metrics.hpp"
#include "aeroact/tracker/handoff.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::config {
class Config;
}
namespace aeroact::model {
class ActionModel;
}

namespace aeroact::eval {

struct Cell {
  std::string scenario_file;
  double rate_hz = 2;
  sampler::GuidanceMode guidance = sampler::GuidanceMode::Self;
  double latency_s = 0.184;
  bool compensate = true;
  std::string label() const;  // "self, 0.184 s, comp"
};

struct EpisodeOutcome {
  sim::EpisodeResult result;
  double peak_accel_jump = 0, peak_jerk_jump = 0;  // reference at chunk switches
  tracker::SwitchGap mean_gap, peak_gap;           // |after - before| of p, v, a, j at the switches
  double consistency_m = -1;                       // mean RMS world distance of consecutive chunks over their overlap
  int inferences = 0;  // every one: accepted + refused (by the service or the tracker) + still in flight at the end
  int chunks_accepted = 0, chunks_refused = 0, chunks_late = 0;
  std::string first_refusal;
  std::string instruction, target;                                              // what the episode flew to
  trajectory::Vec3 target_position = trajectory::Vec3::Constant(std::nan(""));  // search: the target object's centre
};

// One control tick of a flight, for an observer (the dataset writer): the true state and, on the
// ticks a camera frame was taken (every 1 / sim.camera.rate_hz), that frame as the service decodes
// it (RGB and the JPEG it came from).
struct TickSample {
  double t = 0;                                     // episode time
  observation::VehicleState truth;                  // world p, v, a, orientation; proprioception filled
  std::shared_ptr<const observation::Frame> frame;  // null on ticks without one
  // A chunk not the expert's own is being flown: a perturbed one (FlightOptions::chunk_noise), or
  // the model's before the expert takes over (FlightOptions::expert_from_s).
  bool perturbed = false;
  // The task's target (the search object, the tracked target) now, and where the camera sees it:
  // its centre in the frustum (the metrics' v(t)) and its image position, -1 .. 1 from the
  // image's left / top edge to its right / bottom one (privileged: a training aid, never an input).
  trajectory::Vec3 target_position = trajectory::Vec3::Zero();
  bool target_in_view = false;
  double target_image_x = 0, target_image_y = 0;
};

// What an episode flies with besides its cell. The defaults are the grid's: the privileged
// expert, no camera, the scenario's instruction.
struct FlightOptions {
  model::ActionModel* model = nullptr;  // null: the privileged expert
  bool camera = false;                  // render frames into the observation's strided history
  std::string target;                   // search: fly to this object of the scene instead ("" the scenario's)
  std::string instruction;              // "" the scenario's (or "fly to the <target>")
  trajectory::Vec3 start_offset = trajectory::Vec3::Zero();  // added to the drawn start
  double start_yaw_offset = 0;
  // DAgger-style state diversity: each chunk with this probability is flown with Gaussian noise
  // of chunk_noise_std per action element added (the expert then recovers from where it ends).
  double chunk_noise = 0, chunk_noise_std = 0.1;
  uint64_t noise_seed = 0;
  // With a model: the expert takes over from it at this episode time (negative: never). DAgger's
  // data: the expert's recoveries from the states the model's own flight leads to.
  double expert_from_s = -1;
  std::function<void(const TickSample&)> on_tick;
};

EpisodeOutcome run_episode(const config::Config& cfg, const Cell& cell, uint64_t seed,
                           const FlightOptions& options = {});

struct CellSummary {
  Cell cell;
  sim::TableRow row;
  double peak_accel_jump = 0, peak_jerk_jump = 0;  // mean over episodes of each one's peak
  double mean_dp = 0, mean_dv = 0;                 // mean over episodes of the mean switch gap
  double consistency_m = 0;                        // mean over episodes (those with a value)
  double refused_per_episode = 0, late_per_episode = 0;
};

std::vector<CellSummary> summarise(const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes);
void write_markdown(std::ostream& out, const std::vector<CellSummary>& cells);
void write_csv(std::ostream& out, const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes);

}  // namespace aeroact::eval
