#pragma once
// The privileged SITL expert, served through the same model interface as a learned model. It
// knows the episode (scenario file + seed, checked against the simulator's status) and the
// target's ground truth, which reach it by its own feed (on_truth; over DDS, sitl_models.hpp),
// never through the observation every model sees. For each observation it builds candidate
// expert chunks:
//   search - collision-free paths planned with OMPL (RRT-Connect, several independent runs, so
//            an obstacle may be passed on either side) from the vehicle to a standoff point beside
//            the object the instruction names (by name, or colour + category);
//   track  - the target's own (collision-free) path followed `track_standoff` behind it, at a few
//            lateral offsets that stay clear of the corridor walls.
// Each path becomes a smooth trajectory from the observed state (a critically damped follower of
// a carrot moving along the smoothed path at cruise speed) and is labelled into actions with the
// shared trajectory library; candidates that fail the validity checks are dropped. The model's
// velocity field is the exact field of the mixture over the candidates (narrow Gaussians, shorter
// paths weighted up), so the service's sampler and guidance run for real and the distribution is
// genuinely multimodal. With no valid candidate the single candidate is the brake-to-hover chunk.
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "aeroact/model/model.hpp"
#include "aeroact/trajectory/chunk.hpp"
#include "aeroact/trajectory/validity.hpp"

namespace aeroact::config {
class Config;
}
namespace aeroact::world {
struct Episode;
struct SceneObject;
class Scene;
}  // namespace aeroact::world

namespace aeroact::expert {

// `expert`, declared in expert.params (defaults, bounds, units), and the action space.
struct ExpertSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/expert/expert.params"
#undef AEROACT_PARAM
  trajectory::ChunkSpec spec;
  trajectory::YawRule yaw;
  trajectory::VehicleLimits limits;
  static ExpertSettings from_config(const config::Config& cfg);  // `expert`, `trajectory`
};

// The object an instruction names: its full name, else the best colour + category match.
// nullptr when nothing matches (or two objects match equally).
const world::SceneObject* pick_target(const std::string& instruction, const world::Scene& scene);

// The simulator's ground truth of one vehicle's episode, as its status reports it at `stamp_ns`
// (the simulator's clock, which the observation stamps share).
struct EpisodeTruth {
  std::string scenario;  // the scenario's name
  uint64_t seed = 0;
  double episode_time_s = 0;
};

struct Candidate {
  std::vector<trajectory::Vec3> path;  // world waypoints the trajectory follows
  double length = 0;
  model::Chunk chunk;  // 24 x 9 actions
};

class ExpertModel : public model::ActionModel {
 public:
  explicit ExpertModel(ExpertSettings settings);
  ~ExpertModel() override;
  model::ModelInfo info() override;
  std::unique_ptr<model::ModelContext> encode(const observation::Observation& obs) override;
  model::Chunk velocity(model::ModelContext& ctx, const model::Chunk& x, double sigma) override;
  model::Chunk vjp(model::ModelContext& ctx, const model::Chunk& x, double sigma, const model::Chunk& e) override;
  // The simulator's status for `vehicle_id` (thread-safe; the latest one is used, advanced to
  // each observation's t_obs).
  void on_truth(uint32_t vehicle_id, int64_t stamp_ns, const EpisodeTruth& truth);
  // Where a served vehicle is (the simulator's ground truth; thread-safe). A fleet's plans keep
  // fleet_keepout_m (plus clearance) from every other vehicle's latest position.
  void on_position(uint32_t vehicle_id, const trajectory::Vec3& position);
  // The candidates for one observation (what encode builds the mixture from).
  std::vector<Candidate> candidates(const observation::Observation& obs);
  // The candidates the last encode() built its mixture from (for monitoring and tests).
  std::vector<Candidate> last_candidates() const;

 private:
  struct Known {
    EpisodeTruth truth;
    int64_t stamp_ns = 0;
    std::shared_ptr<const world::Episode> episode;  // built from (scenario, seed) on first use
  };
  // The vehicle's episode and its episode time at t_obs; ModelError before any status.
  std::pair<std::shared_ptr<const world::Episode>, double> episode_for(const observation::Observation& obs);
  ExpertSettings settings_;
  mutable std::mutex mutex_;        // last_, and one planning at a time
  mutable std::mutex truth_mutex_;  // known_
  std::map<uint32_t, Known> known_;
  std::map<uint32_t, trajectory::Vec3> positions_;  // guarded by truth_mutex_
  // Each vehicle's candidate trajectories of its last plan, their next fleet_path_horizon_s
  // (points ~0.25 m apart) and when they were planned (guarded by truth_mutex_).
  struct Planned {
    int64_t t_obs_ns = 0;
    std::vector<trajectory::Vec3> points;
  };
  std::map<uint32_t, Planned> planned_;
  std::vector<Candidate> last_;
};

}  // namespace aeroact::expert
