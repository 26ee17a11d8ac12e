#include "planner.hpp"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace aeroact::expert {
namespace ob = ompl::base;
namespace og = ompl::geometric;

void seed_planner(uint64_t seed) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  static bool seeded = false;  // OMPL's seed is process-wide and must be set before any planner
  if (!seeded) ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
  seeded = true;
}

bool segment_clear(const world::Scene& scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double clearance) {
  return !scene.swept(a, b, clearance).touching;
}

std::vector<std::vector<Eigen::Vector3d>> plan_paths(const world::Scene& scene, const PlanRequest& r) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  if (segment_clear(scene, r.start, r.goal, r.clearance)) {
    out.push_back({r.start, r.goal});  // the straight line is one candidate when it is free
  }
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) bounds.setLow(i, r.lower[i]), bounds.setHigh(i, r.upper[i]);
  space->setBounds(bounds);
  // Motion checks every 5 cm.
  space->setLongestValidSegmentFraction(0.05 / std::max(space->getMaximumExtent(), 1e-3));
  for (int run = 0; run < r.runs; ++run) {
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker([&](const ob::State* s) {
      const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
      return !scene.touching(Eigen::Vector3d(v->values[0], v->values[1], v->values[2]), r.clearance).touching;
    });
    ob::ScopedState<> start(space), goal(space);
    for (int i = 0; i < 3; ++i) start[i] = r.start[i], goal[i] = r.goal[i];
    ss.setStartAndGoalStates(start, goal);
    ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
    if (ss.solve(r.time_s) != ob::PlannerStatus::EXACT_SOLUTION) continue;
    ss.simplifySolution(r.time_s);
    const auto& path = ss.getSolutionPath();
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < path.getStateCount(); ++i) {
      const auto* v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>();
      pts.emplace_back(v->values[0], v->values[1], v->values[2]);
    }
    out.push_back(std::move(pts));
  }
  return out;
}

}  // namespace aeroact::expert
