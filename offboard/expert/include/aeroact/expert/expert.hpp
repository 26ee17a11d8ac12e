#pragma once
// The privileged SITL expert, served through the same model interface as a learned model. It
// knows the episode (scenario file + seed, checked against the simulator's status) and the
// target's ground truth, and for each observation builds candidate expert chunks:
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
#include <memory>
#include <mutex>
#include <string>

#include "aeroact/model/model.hpp"
#include "aeroact/trajectory/chunk.hpp"
#include "aeroact/trajectory/validity.hpp"

namespace aeroact::config {
class Config;
}
namespace aeroact::sim {
struct Episode;
struct SceneObject;
class Scene;
}  // namespace aeroact::sim

namespace aeroact::expert {

struct ExpertSettings {
  std::string scenario;  // scenario file of the episode the simulator runs
  double cruise_speed = 1.2;
  double search_standoff = 1.5;  // m, horizontal, from the searched object's centre
  double search_altitude = 1.2;
  double track_standoff = 2.5;  // m behind the target along its path
  double track_lateral = 0.4;   // m, lateral offset of the side candidates
  double clearance = 0.45;      // m, vehicle radius plus margin kept from obstacles
  int candidates = 3;
  double planning_time_s = 0.05;  // per OMPL run
  double chunk_std = 0.03;        // per action element, of each mixture component
  double length_temperature_m = 1.0;
  uint64_t planner_seed = 1;
  trajectory::ChunkSpec spec;
  trajectory::YawRule yaw;
  trajectory::VehicleLimits limits;
  static ExpertSettings from_config(const config::Config& cfg);  // `expert`, `trajectory`
};

// The object an instruction names: its full name, else the best colour + category match.
// nullptr when nothing matches (or two objects match equally).
const sim::SceneObject* pick_target(const std::string& instruction, const sim::Scene& scene);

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
  // The candidates for one observation (what encode builds the mixture from).
  std::vector<Candidate> candidates(const observation::Observation& obs);
  // The candidates the last encode() built its mixture from (for monitoring and tests).
  std::vector<Candidate> last_candidates() const;

 private:
  const sim::Episode& episode_for(const observation::Observation& obs);
  ExpertSettings settings_;
  mutable std::mutex mutex_;
  std::unique_ptr<sim::Episode> episode_;
  std::vector<Candidate> last_;
};

}  // namespace aeroact::expert
