# track_corridor.yaml with sharper turns (60-95 deg instead of 25-60 deg): the target changes
# direction more, so where it goes next is less like where it went. Not in any dataset; the
# README's 9-vs-1 section evaluates the learned heads on it (aeroact-mission-eval
# --track-scenario deploy/scenarios/track_sharp_turns.yaml). Wider turns than 95 deg find no
# self-avoiding corridor of these segment lengths.
name: track-sharp-turns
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
  turn_min_deg: 60
  turn_max_deg: 95
  speed: 1.0
  altitude: 1.2
  standoff: 2.5
  target_size: 0.4
  target_colour: orange
