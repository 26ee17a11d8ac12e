#pragma once
// OMPL stays behind this header (its headers pull in Boost).
#include <vector>

#include "aeroact/world/scene.hpp"

namespace aeroact::expert {

struct PlanRequest {
  Eigen::Vector3d start, goal;
  Eigen::Vector3d lower, upper;  // box the path stays in
  double clearance = 0.45;
  double time_s = 0.05;
  int runs = 3;
};

// Independent RRT-Connect runs, each simplified; empty when no run found a path.
std::vector<std::vector<Eigen::Vector3d>> plan_paths(const world::Scene& scene, const PlanRequest& request);
// Whether the straight segment keeps the clearance (swept check).
bool segment_clear(const world::Scene& scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double clearance);
void seed_planner(uint64_t seed);

}  // namespace aeroact::expert
