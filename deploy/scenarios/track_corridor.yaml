# Isaac-tracking-like: an orange target cube moves through random corridors (generated from the
# episode seed, or read from a saved path with corridor.path_file) and the vehicle, starting
# behind it, has to keep it in view.
name: track-corridor
task: track
instruction: follow the orange cube
duration_s: 30
start:
  position_spread: [0.3, 0.3, 0.1]
  yaw_spread: 0.2
  airborne: true
target: orange cube
corridor:
  segments: 5
  segment_length_min: 5
  segment_length_max: 8
  width: 3.5
  turn_min_deg: 25
  turn_max_deg: 60
  speed: 1.0
  altitude: 1.2
  standoff: 2.5
  target_size: 0.4
  target_colour: orange
