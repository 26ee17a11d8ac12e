#pragma once
// Shared helpers of the simulator tests: settings from the compiled-in defaults, and small
// episodes built by hand.
#include "aeroact/config/config.hpp"
#include "aeroact/sim/simulator.hpp"

namespace aeroact::sim::simtest {
using namespace aeroact::world;  // scenes and scenarios (services/world)

inline SimSettings default_settings() {
  return SimSettings::from_config(config::Config::defaults());
}

// An empty room (no walls) with one grey box far away as the search target.
inline Episode empty_episode(const Vec3& start, bool airborne = true, double duration = 10) {
  Episode e;
  e.scenario = "test";
  e.task = Task::Search;
  e.duration_s = duration;
  e.start_position = start;
  e.airborne = airborne;
  SceneObject target;
  target.name = "far box";
  target.shape.centre = Vec3(50, 0, 0.5);
  target.shape.size = Vec3(1, 1, 1);
  e.scene.objects.push_back(target);
  e.target = target.name;
  return e;
}

}  // namespace aeroact::sim::simtest
