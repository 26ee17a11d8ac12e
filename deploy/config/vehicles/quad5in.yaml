# A 5-inch, 250 mm class quadrotor (heavier, more inertia, slower motors than the default
# 3.5-inch cinewhoop). Use with --config deploy/config/vehicles/quad5in.yaml.
vehicle:
  name: quad5in
  mass: 0.90
  inertia: [3.5e-3, 3.5e-3, 6.0e-3]
  arm_length: 0.125
  max_motor_thrust: 9.0
  max_motor_speed: 3000.0
  idle_fraction: 0.05
  motor_time_constant: 0.040
  torque_coefficient: 0.016
  drag: [0.30, 0.30, 0.45]
  radius: 0.16
  ground_clearance: 0.04
