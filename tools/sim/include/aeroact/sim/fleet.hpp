#pragma once
// A fleet file (deploy/scenarios/fleet_*.yaml): several vehicles in one scenario's world, each
// flown by its own aeroact-sim and onboard processes, one inference service serving them all.
// Per vehicle: its namespace and id, the object it searches (another object of the same world)
// and where it starts relative to the scenario's start.
//   scenario: search_yellow_mat.yaml          # relative to the fleet file
//   vehicles:
//     - {namespace: drone0, id: 0, target: yellow foam mat, start_offset: [0, 0, 0]}
//     - {namespace: drone1, id: 1, target: purple foam mat, start_offset: [0, 3, 0]}
#include <Eigen/Core>
#include <string>
#include <vector>

namespace aeroact::sim {

struct FleetVehicle {
  std::string ns;
  uint32_t id = 0;
  std::string target;  // empty: the scenario's own
  Eigen::Vector3d start_offset = Eigen::Vector3d::Zero();
};

struct Fleet {
  std::string scenario_file;  // resolved against the fleet file's folder
  std::vector<FleetVehicle> vehicles;
  // Throws world::ScenarioError naming the file and the key of anything missing or malformed
  // (a namespace or id used twice, starts closer than 1 m).
  static Fleet load(const std::string& path);
  static Fleet parse(const std::string& yaml_text, const std::string& origin, const std::string& folder);
  const FleetVehicle* find(const std::string& ns) const;
};

}  // namespace aeroact::sim
