# Three vehicles in the world of search_yellow_mat.yaml (the same seed, the same room), each
# searching its own object from its own start, 3 m apart: deploy/launch/sitl_fleet.yaml flies
# them with one inference service (aeroact-sim --fleet; tools/sim/include/aeroact/sim/fleet.hpp).
scenario: search_yellow_mat.yaml
vehicles:
  - {namespace: drone0, id: 0, target: yellow foam mat, start_offset: [0, 0, 0]}
  - {namespace: drone1, id: 1, target: purple foam mat, start_offset: [0, 3, 0]}
  - {namespace: drone2, id: 2, target: green crate, start_offset: [0, -3, 0]}
