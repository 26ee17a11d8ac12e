#pragma once
// Scenarios (YAML files in deploy/scenarios/): the two task families of the paper's Isaac Lab
// evaluation, rebuilt for this simulator.
//   search - a named object among distractors ("fly to the yellow foam mat");
//   track  - a target moving through random corridors along a saved (or generated) trajectory.
// Every random draw (initial state, distractor placement, corridor) comes from the episode seed,
// so an episode is reproduced exactly from (scenario file, seed).
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "aeroact/world/scene.hpp"

namespace aeroact::world {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Task { Search, Track };
const char* to_string(Task t);

// A target path: positions at increasing times, linearly interpolated (dense: every 0.05 s).
struct TargetPath {
  std::vector<double> t;
  std::vector<Vec3> p;
  Vec3 position(double time) const;
  Vec3 velocity(double time) const;
  double duration() const { return t.empty() ? 0 : t.back(); }
  // CSV "t,x,y,z" with a header line, the format `target_path_file` reads.
  std::string to_csv() const;
  static TargetPath from_csv(const std::string& text, const std::string& origin);
};

struct StartState {
  Vec3 position = Vec3(0, 0, 1.2);
  double yaw = 0;
  Vec3 position_spread = Vec3::Zero();  // uniform +- per axis
  double yaw_spread = 0;
  bool airborne = true;  // true: hovering, armed (as the Isaac episodes start); false: on the floor
};

struct Episode {
  std::string scenario;  // the scenario's name
  Task task = Task::Search;
  uint64_t seed = 0;
  std::string instruction;
  double duration_s = 20;
  Scene scene;
  std::string target;      // name of the searched object or the tracked target
  TargetPath target_path;  // track only
  Vec3 start_position = Vec3::Zero();
  double start_yaw = 0;
  bool airborne = true;
  double env_success_radius = 1.0;  // search: the environment's own success test (and slow)
  double env_success_speed = 0.5;

  const SceneObject& target_object() const;
  Vec3 target_position(double t) const;  // centre of the target at time t
};

struct Scenario {
  std::string name;
  Task task = Task::Search;
  std::string instruction;
  double duration_s = 20;
  double arena_half_size = 10;  // walls at +-this (0: no walls)
  double wall_height = 3;
  StartState start;
  std::vector<SceneObject> objects;  // fixed objects (the search target among them)
  std::string target;
  double env_success_radius = 1.0, env_success_speed = 0.5;
  // Random distractors (search).
  struct Distractors {
    int count = 0;
    Vec3 region_min = Vec3(-6, -6, 0), region_max = Vec3(6, 6, 0);
    double min_separation = 1.5;
    bool randomize_target = true;  // the target's position is drawn from the region too
  } distractors;
  // Corridor and target motion (track).
  struct Corridor {
    int segments = 5;
    double segment_length_min = 5, segment_length_max = 9;
    double width = 3.5;
    double turn_min_deg = 25, turn_max_deg = 70;
    double speed = 1.0;        // target speed, m/s
    double altitude = 1.2;     // target altitude, m
    double standoff = 2.5;     // start behind the target by this much
    double target_size = 0.4;  // target cube edge
    std::string target_colour = "orange";
    std::string path_file;  // a saved target path (CSV); empty: generate from the seed
  } corridor;

  // Throws ScenarioError naming the file and key of anything missing or malformed.
  static Scenario load(const std::string& path);
  static Scenario parse(const std::string& yaml_text, const std::string& origin);

  Episode make_episode(uint64_t seed) const;
};

}  // namespace aeroact::world
