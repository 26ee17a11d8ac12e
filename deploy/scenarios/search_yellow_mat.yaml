# Isaac-reaching-like search: a named object among distractors in a walled room. The target and
# the distractors are placed at random in the region from the episode seed; the vehicle starts
# hovering near the origin, facing +x.
name: search-yellow-mat
task: search
instruction: fly to the yellow foam mat
duration_s: 25
arena: {half_size: 9, wall_height: 3}
start:
  position: [-6.0, 0.0, 1.2]
  yaw: 0.0
  position_spread: [0.5, 1.0, 0.2]
  yaw_spread: 0.4
  airborne: true
target: yellow foam mat
env_success: {radius: 1.0, max_speed: 0.5}
objects:
  - {name: yellow foam mat, category: mat, colour: yellow, shape: box, size: [1.2, 0.8, 0.05], position: [4, 0, 0.025], solid: false}
  - {name: red cube, category: box, colour: red, shape: box, size: [0.6, 0.6, 0.6], position: [0, 3, 0.3]}
  - {name: blue barrel, category: barrel, colour: blue, shape: cylinder, size: [0.5, 0.5, 1.0], position: [2, -3, 0.5]}
  - {name: green crate, category: box, colour: green, shape: box, size: [0.8, 0.5, 0.5], position: [-2, 2, 0.25]}
  - {name: purple foam mat, category: mat, colour: purple, shape: box, size: [1.2, 0.8, 0.05], position: [3, 4, 0.025], solid: false}
  - {name: white pillar, category: pillar, colour: white, shape: cylinder, size: [0.3, 0.3, 2.5], position: [0, -1, 1.25]}
distractors:
  count: 5
  region_min: [-2.0, -6.0, 0]
  region_max: [7.0, 6.0, 0]
  min_separation: 2.0
  randomize_target: true
