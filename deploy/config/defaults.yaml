# AeroAct configuration: every key the stack reads, with its default and meaning.
# This file is the one place defaults live (it is compiled into every program). A user config
# (--config FILE) overrides any subset; a key that is not listed here is refused as unknown, and
# `--set key=value` overrides single keys on the command line.

transport:
  # DDS implementation: fastdds | cyclonedds. The environment variable AEROACT_DDS_IMPLEMENTATION
  # overrides it (as RMW_IMPLEMENTATION does in ROS 2; rmw_fastrtps_cpp / rmw_cyclonedds_cpp are
  # accepted there too).
  implementation: fastdds
  # DDS domain id (0..232). ROS_DOMAIN_ID overrides it, as in ROS 2.
  domain_id: 0
  # ROS namespace of this vehicle: topics become rt/<namespace>/<name>.
  namespace: drone0
  # The vehicle this process serves (onboard processes, the simulator); --vehicle-id.
  vehicle_id: 0
  # The process's clock: false - system time; true - the simulator's /clock (lockstep SITL),
  # subscribed by the node itself, as ROS 2's use_sim_time; --sim-time.
  use_sim_time: false
  # Tests and demonstrations: this process's clock (its node's: every stamp it makes, every age
  # it judges) reads this many seconds ahead of the system's, as on a host whose clock is off.
  # aeroact-clocksync measures it; the latency stages must not show it. System time only.
  inject_clock_offset_s: 0.0
  # Topic renames for this process, ROS 2 style "from:=to", e.g.
  # ["camera/image/compressed:=camera/color/image_raw/compressed"]. The topics and their types
  # are declared once, in services/topics/include/aeroact/topics/topics.def (aeroact-record --list).
  remap: []
  # Network the participants may use:
  #   default  - the vendor's own defaults (all interfaces, multicast discovery), or the vendor's
  #              XML when FASTRTPS_DEFAULT_PROFILES_FILE / CYCLONEDDS_URI is set;
  #   loopback - 127.0.0.1 only, unicast discovery (one machine; tests, SITL);
  #   unicast  - the interface below, discovery by unicast to `peers` (WiFi without multicast).
  network: default
  # Interface address for `unicast` (e.g. 192.168.1.20); empty: let the vendor choose.
  interface: ""
  # Unicast discovery peers for `unicast` (host names or addresses).
  peers: []
  # Highest participant index probed on each peer (both vendors map index -> port the same way).
  max_participants_per_host: 32
  # Reliable writers announce (heartbeat) this often; Fast DDS's 3 s default stalls under loss.
  heartbeat_period_s: 0.1
  # DDS Security (Fast DDS only: Debian's Cyclone DDS has no security plugins). A keystore made
  # by deploy/security/make_keystore.sh; empty: off. ROS_SECURITY_KEYSTORE overrides it, as in
  # ROS 2. The enclave is this process's identity in it (default: its node name, e.g.
  # aeroact_safety); ROS_SECURITY_ENCLAVE_OVERRIDE overrides it.
  security:
    keystore: ""
    enclave: ""

trajectory:
  # The action space (paper appendix): p actions per chunk, one per t_data, each the endpoint of
  # a quintic segment of segment_duration seconds in the yaw-aligned local frame.
  num_actions: 24
  t_data: 0.1
  segment_duration: 2.0
  # Reference yaw (the actions carry none): hold | velocity | endpoint (see chunk.hpp). Chosen by
  # evaluation (aeroact-mission-eval, README "Chunk execution"): endpoint keeps the camera on
  # where the plan goes and so on a tracked target (centered 76-85 % vs 50-57 % for velocity).
  yaw_rule: endpoint
  yaw_rate_limit: 1.5        # rad/s
  yaw_min_speed: 0.3         # m/s: below it, velocity mode holds the yaw
  yaw_min_distance: 0.3      # m: within it, endpoint mode holds the yaw
  # A chunk outside these limits is refused with the action and field that broke them.
  limits: !params services/trajectory/include/aeroact/trajectory/limits.params

vehicle:
  # The airframe, shared by the simulator and the tracker. Default: a 3.5-inch cinewhoop class
  # quadrotor with an onboard computer and camera, like the paper's aircraft. A larger frame is
  # in deploy/config/vehicles/quad5in.yaml (pass it with --config).
  name: cinewhoop35
  gravity: 9.81                   # m/s^2, the one value every model of the vehicle uses
  mass: 0.60                      # kg, all up
  inertia: [1.3e-3, 1.3e-3, 2.2e-3]  # kg m^2, body x, y, z (FLU)
  arm_length: 0.075               # m, centre to motor (X frame, motors at +-45 and +-135 deg)
  max_motor_thrust: 6.0           # N per motor at full speed (thrust-to-weight ~4)
  max_motor_speed: 3500.0         # rad/s at full thrust; thrust = k_f w^2
  idle_fraction: 0.05             # armed idle speed, fraction of max_motor_speed
  motor_time_constant: 0.030      # s, first-order lag of motor speed
  torque_coefficient: 0.012       # m, yaw reaction torque / thrust of one propeller
  drag: [0.20, 0.20, 0.30]        # N/(m/s), linear drag in the body frame
  radius: 0.10                    # m, the collision sphere
  ground_clearance: 0.03          # m, body origin above the floor when landed

sim:
  # Simulation step of the rigid-body integrator (RK4) and of the flight controller's loop.
  physics_rate_hz: 1000
  # Seed of every random draw (initial state, noise, dropouts, scenario generation).
  seed: 1
  scenario: deploy/scenarios/search_yellow_mat.yaml
  # Clock: realtime (sim time paced by the wall clock, stamps on the system clock) or lockstep
  # (sim time published on /clock; the simulator waits each tick for the command stamped with
  # that tick, so the stack runs as fast as it can compute, deterministically).
  clock:
    mode: realtime
    tick_s: 0.01                  # lockstep tick and the period of the published clock
    lockstep_timeout_s: 2.0       # wall seconds to wait for a command before ticking on (warned)
  # Several vehicles in one world (deploy/launch/sitl_fleet.yaml): one aeroact-sim per vehicle,
  # the same scenario and seed, each hearing the others' sim/ground_truth. Another vehicle is a
  # solid box of this size where its ground truth last put it: flown into, it is a collision
  # (named after its namespace), and the camera sees it. Real time only.
  fleet:
    others: []                    # the other vehicles' namespaces, e.g. [drone1, drone2]
    body_size: [0.4, 0.4, 0.15]   # m, x y z of each other vehicle's box
  # Flight controller in rate mode (Betaflight/PX4 style): body-rate loop, mixer, failsafe.
  fc:
    # Rate loop: commanded angular acceleration (w_cmd - w) / tau per axis; with the motor lag
    # tau_m the closed loop is tau tau_m s^2 + tau s + 1 (damping 0.5 sqrt(tau / tau_m)).
    rate_time_constant: [0.06, 0.06, 0.10]  # s, roll/pitch/yaw
    rate_integral_gain: [2.0, 2.0, 1.0]     # 1/s, integral action on the rate error
    max_body_rate: [12.0, 12.0, 6.0]        # rad/s, commands are clamped to these
    command_timeout_s: 0.25       # no command this long: failsafe
    # Failsafe after the timeout: drop (motors stop, as Betaflight's stage-2 drop) or
    # level_descend (level the attitude and descend at failsafe_thrust_ratio of hover thrust).
    failsafe: level_descend
    failsafe_thrust_ratio: 0.85
    arm_max_tilt_deg: 25.0        # arming is refused when tilted more (small-angle check)
    arm_max_thrust_ratio: 0.3     # ... or when the commanded thrust is above this share of max
  mocap:
    rate_hz: 120
    latency_s: 0.010              # capture -> publish
    position_noise_m: 0.0005      # standard deviation per axis
    attitude_noise_rad: 0.003     # standard deviation of a small rotation per axis
    dropout_rate_hz: 0.0          # mean rate of random dropouts starting
    dropout_duration_s: 0.5
    frame_id: world
  imu:
    rate_hz: 400
    accel_noise: 0.05             # m/s^2 standard deviation per sample
    gyro_noise: 0.005             # rad/s standard deviation per sample
    accel_bias_walk: 0.001        # m/s^2 per sqrt(s), bias random walk
    gyro_bias_walk: 0.0001        # rad/s per sqrt(s)
    accel_bias_initial: 0.05      # m/s^2 standard deviation of the initial bias
    gyro_bias_initial: 0.005      # rad/s
    accel_range: 156.9            # m/s^2 (16 g): readings saturate here
  ground_truth_rate_hz: 100
  camera:
    # D435i-like colour camera, pinhole, no distortion.
    width: 320
    height: 240
    fx: 231.0                     # px (69 deg horizontal field of view at 320 px)
    fy: 231.0
    cx: 160.0
    cy: 120.0
    rate_hz: 10
    jpeg_quality: 85
    near_m: 0.05
    far_m: 60.0
    position: [0.05, 0.0, 0.02]   # m, camera centre in the body frame
    pitch_deg: 0.0                # up-tilt of the optical axis above body x
    enabled: true
  # What the simulator publishes, in the vehicle's namespace (transport.namespace).
  # Scoring (paper appendix, "Evaluation Metrics").
  metrics:
    centered_threshold: 0.25      # tau_c, normalized image-plane offset
    search_success_radius: 2.0    # tau_s, m
    view_success_ratio: 0.8       # tracking view success: in-view rate at least this
    sample_rate_hz: 50            # metric samples per second of simulation

control:
  # Geometric SE(3) controller (the tracker's baseline and fallback; also flies the simulator's
  # scripted pilot): PD on position/velocity, P on attitude error, flatness feedforward.
  geometric: !params onboard/control/include/aeroact/control/geometric.params

fc:
  # The flight-controller bridges (aeroact-fc-msp, aeroact-fc-px4; the README's "Real aircraft").
  # Collective thrust to the FC's throttle, from one hover calibration.
  thrust: !params onboard/fc/include/aeroact/fc/thrust_map.params
  # Betaflight over MSP; rc: fc/command as RC channels (the Betaflight settings it assumes).
  msp: !params onboard/fc/include/aeroact/fc/msp_bridge.params
    rc: !params onboard/fc/include/aeroact/fc/betaflight.params
  # PX4 over DDS, to its uXRCE-DDS agent.
  px4: !params onboard/fc/include/aeroact/fc/px4_bridge.params

mocap:
  # The motion-capture clients (aeroact-mocap-natnet, aeroact-mocap-vrpn) publish one
  # geometry_msgs/PoseStamped per rigid body listed here, on <namespace>/mocap/pose, z-up, stamped
  # with the capture time: [{name: RaceQuad, namespace: drone0}] (Motive's asset name), or
  # {id: 2, namespace: drone1} (its streaming id); namespace omitted: the client's own.
  rigid_bodies: []
  natnet: !params onboard/mocap/include/aeroact/mocap/natnet.params
  vrpn: !params onboard/mocap/include/aeroact/mocap/vrpn.params

estimator:
  # imu_mocap: error-state Kalman filter on SO(3), IMU propagation, mocap correction at the
  # capture time (latency compensated); mocap_only: constant-acceleration filter on the poses.
  mode: imu_mocap
  output_rate_hz: 200            # Odometry / state / status publishing (>= 100)
  # Subtracted from PoseStamped stamps to get the capture time. 0 when the driver stamps with the
  # capture time (our simulator, vrpn_mocap with use_vrpn_timestamps); the system's measured
  # latency when it stamps on arrival (vrpn_mocap's default).
  mocap_latency_s: 0.0
  latency_compensation: true     # apply each pose at its capture time (rewind and re-propagate)
  history_s: 0.5                 # how late a pose may arrive and still be used
  accel_noise: 0.1               # m/s^2 per IMU sample
  gyro_noise: 0.01               # rad/s per IMU sample
  accel_bias_walk: 0.002         # m/s^2/sqrt(s)
  gyro_bias_walk: 0.0002         # rad/s/sqrt(s)
  accel_bias_initial: 0.1
  gyro_bias_initial: 0.01
  mocap_position_std: 0.002      # m
  mocap_attitude_std: 0.01       # rad
  gate_chi2: 22.46               # Mahalanobis gate on the 6-dof pose residual (99.9 %)
  reset_after_rejections: 30     # consecutive rejected poses before re-initialising on mocap
  mocap_only:
    jerk_noise: 30.0             # m/s^3
    gate_sigma: 6.0
  health: !params onboard/estimation/include/aeroact/estimation/health.params

safety:
  # The safety monitor owns the flight mode (disarmed -> armed -> takeoff -> hover -> policy ->
  # hold -> land -> disarmed, and killed) and the flight controller's input: it forwards the
  # tracker's commands only in `policy`; in takeoff/hover/hold/land its own guard controller
  # (geometric, on its own mocap-only view of the state) flies.
  rate_hz: 100                   # monitor and guard loop (realtime); lockstep: every /clock tick
  initial_mode: disarmed         # disarmed | hover (hover: SITL episodes that start airborne)
  # Asked to stop (SIGTERM, the launcher stopping everything) while airborne: land and disarm
  # first, for at most this long (s), then exit; a second signal exits at once. With no mocap
  # pose for 1 s there is nothing to land with: it exits, and the FC's own failsafe flies.
  stop_land_timeout_s: 30.0
  # A step this late after the one before (s) means the host froze (every process with it: a
  # loaded SITL laptop, a companion computer swapping): nothing could be heard meanwhile, so the
  # silence triggers (mocap, estimator, reference, offboard, tracker_command) judge only the time
  # the monitor was awake: frozen time is left out up to twice the trigger's timeout (a dead input
  # is still caught within three timeouts). Each stall is logged and counted. At least 1/rate_hz.
  stall_after_s: 0.05
  # Part of the host may freeze while the monitor goes on: a hypervisor stops one virtual CPU
  # (the CI saw the tracker frozen 0.114 s, the monitor on the other CPU holding on "tracker
  # command: none"). With this on (real time only), a thread pinned to each CPU the monitor may
  # run on wakes every 5 ms; a CPU whose thread has not run for stall_after_s ran nothing
  # meanwhile, and that frozen time is left out of the silence triggers as above (same cap, each
  # freeze logged and counted). A process hung on a CPU that runs is still caught on time.
  cpu_witness: true
  takeoff_altitude: 1.2          # m above the take-off point
  climb_rate: 0.5                # m/s, take-off
  land_descent_rate: 0.4         # m/s
  hold_brake_time_s: 1.5         # hold: brake to a stop over this long
  landed_height: 0.15            # m: below this (and slow) for landed_time_s counts as landed
  landed_time_s: 0.5
  arm_max_height: 0.3            # m: arming only on the ground
  arm_max_tilt_deg: 20.0
  max_thrust_ratio: 0.9          # tracker commands above this share of max thrust are invalid
  max_body_rate: 10.0            # rad/s, tracker commands above this are invalid
  # Attitude and body-rate triggers judge measurements at most this old (s): the last mocap pose,
  # else the estimator's IMU-propagated attitude, and the IMU's gyro; never the monitor's own
  # extrapolation over a mocap gap (that once killed a healthy vehicle: "tilt 74 deg", true 13).
  measurement_max_age_s: 0.05
  imu_required: true             # arming refused without a fresh IMU sample (imu/data)
  # Touchdown with mocap lost (the FC's own failsafe descending blind): an IMU impact (specific
  # force above g by impact_accel), then at rest (|f| within rest_accel of g, |w| < rest_rate)
  # for landed_time_s: the monitor disarms (else the FC keeps the motors spinning on the floor).
  touchdown: {impact_accel: 10.0, rest_accel: 0.5, rest_rate: 0.2}
  # The floor trigger (policy mode) fires where braking at this deceleration (m/s^2) would stop
  # the vehicle at geofence.min_height: early enough to stop, not when it is there.
  floor_brake_accel: 4.0
  # The monitor's own mocap view gates jumps like the estimator, but gives in sooner: a real
  # flip must not hide behind the gate for long.
  mocap_reset_after_rejections: 5
  # Failsafe triggers. Actions, from mildest: hold (brake and hold position), land (descend at
  # land_descent_rate), fc_failsafe (stop commanding: the flight controller's own failsafe levels
  # and descends, as on a radio loss), kill (motors off). A trigger never replaces a more severe
  # action already taken. Each firing is published in SafetyStatus and logged with its reason.
  triggers:
    # geofence: a box and a clearance above the floor (z = 0, the mocap ground plane). Outside
    # the box: land. In policy mode below min_height: hold (which climbs back to it). The
    # tracker refuses a chunk whose reference would leave the box or go below min_height.
    geofence:       {enabled: true, min: [-15.0, -15.0, -1.0], max: [15.0, 15.0, 4.0], min_height: 0.25,
                     action: land}
    attitude:       {enabled: true, max_tilt_deg: 70.0, action: kill}
    body_rate:      {enabled: true, max_rate: 20.0, action: kill}
    estimator:      {enabled: true, timeout_s: 0.5, action: land}      # estimator lost or silent
    mocap:          {enabled: true, timeout_s: 0.3, action: fc_failsafe}  # own mocap view stale
    # reference: the executing chunk is older than its horizon (p t_data = 2.4 s: it has run out
    # and the tracker is braking), or the tracker status is silent. Policy mode only.
    reference:      {enabled: true, max_age_s: 2.4, timeout_s: 0.5, action: hold}
    offboard:       {enabled: true, timeout_s: 1.0, action: hold}      # policy only (PX4 COM_OF_LOSS_T)
    tracker_command: {enabled: true, timeout_s: 0.1, action: hold}     # policy only: late or invalid
    floor:          {enabled: true, action: hold}   # policy only: would stop below geofence.min_height

tracker:
  controller: om_mpc             # om_mpc | se3 (the geometric baseline; also the MPC's fallback)
  rate_hz: 100                   # control loop (realtime); lockstep: every estimator output tick
  # The command path as the tracker models it (tracker.hpp): each command acts this long after it
  # is computed (transport + forwarding + FC), through the FC's first-order rate response; the
  # OM-MPC controls the state predicted for then. 0: no prediction. Without it the OM-MPC falls
  # into a limit cycle from ~5 ms of delay (aeroact-bench-tracker --delay-sweep).
  delay_model:
    command_delay_s: 0.02
    rate_time_constant_s: [0.06, 0.06, 0.10]   # the FC's rate loop (sim.fc.rate_time_constant in SITL)
  # OM-MPC (on-manifold MPC) on the error state (dp, dv, dtheta); inputs collective acceleration
  # and body rates. The public re-implementations' weights (Q = 15000/40/80, R = 0.5/0.6 over
  # 20 x 10 ms) are too stiff for this simulator's motor lag and rate loop (they crash it: see
  # aeroact-bench-tracker); these are softer, over a 1 s horizon (tuned with the benchmark).
  mpc: !params onboard/control/include/aeroact/control/ommpc.params
  # Chunk hand-off (onboard/tracker/include/aeroact/tracker/handoff.hpp).
  handoff:
    late_tolerance_s: 0.02       # a planned chunk (t_exec set) may start this long after its t_exec; later: refused as late
    anchor: committed            # committed (reference flown at t_obs) | estimated (state the policy saw)
    blend_time_s: 0.2            # switch to a new chunk over this long, continuous in p, v, a
    # ... or longer, as long as the gap needs to keep what closing it adds to the chunk's own
    # demands within these peaks (jerk is tilt rate: ~3 rad/s at 30 m/s^3). Up to the chunk's
    # end; beyond that the chunk is refused as an infeasible switch. (The first chunk after a
    # hold, planned on top of one that never arrived, starts 0.3 m ahead at 1 m/s: closed over
    # 0.2 s that asked for 11 m/s^2 and ~190 m/s^3, and the vehicle, tilting at its 8 rad/s rate
    # limit, overshot to 70 degrees.)
    blend_max_accel: 4.0         # m/s^2
    blend_max_jerk: 30.0         # m/s^3
    stop_time_s: 2.0             # when a chunk runs out, brake to rest over this long
    # The clock t_obs is stamped on minus the tracker's, subtracted from t_obs. t_obs is the
    # newest frame's capture stamp: with the camera on the onboard computer (SITL, the reference
    # aircraft) it is already on the tracker's clock and this stays 0, whatever the offboard
    # host's clock says. Set it for a camera stamped on another host's clock.
    clock_offset_s: 0.0
    # Such a camera stamped on the offboard host: take the offset from aeroact-clocksync's
    # ClockOffset (clock/offset) while it is valid; the fixed value above until then. (The
    # latency reports and the inference service's frame-age checks use the estimate always.)
    use_clock_offset_estimate: false
    # Refusals of well-formed but wrong chunks (each logged and reported with its rule):
    max_observation_age_s: 1.5   # starting more than this after its observation (the paper flies ~0.8 s)
    min_useful_horizon_s: 1.0    # leaving less than this of its 2.4 s horizon to fly
    max_plan_start_yaw_rad: 0.5  # a plan start yawed further from our reference (a flipped frame)
    # A plan start further than this from our committed reference is not trusted (the sender's
    # replay chained onto something we never flew): the chunk is decoded from ours (re-anchored).
    # Nearer, it blends (the first chunk after a hold starts where the vehicle was seen moving).
    # Its reference, brake included, must stay inside safety.triggers.geofence (box and
    # min_height) or the chunk is refused.
    plan_start_tolerance_m: 2.0
    # The vehicle further than this from its reference (pushed off, stuck): the tracker holds
    # where the vehicle is and the next chunk starts there, instead of chaining onto a reference
    # the vehicle is not on.
    reanchor_distance_m: 1.0

inference:
  # The offboard inference service (aeroact-inference). One process serves every vehicle listed;
  # its topics are /<namespace>/<topic> for the vehicle's camera image, state, instruction,
  # clock offset and latency reports in, its action chunks and heartbeat out (topics.def).
  vehicles:
    - {id: 0, namespace: drone0}
  rate_hz: 2.0                   # per vehicle; the paper evaluates 1, 2 and 5 Hz; 0: back to back
  # Rate mode, real time: a due inference waits for the next camera frame when the newest one
  # arrived more than frame_fresh_s ago (at most frame_wait_s), so it starts on a fresh frame
  # instead of one up to a frame period old (the "queue" stage of the latency reports).
  frame_fresh_s: 0.01
  frame_wait_s: 0.11
  # Several vehicles: those due at once are sampled together, each model call made once for all
  # of them (a GPU answers a batch in about the time of one), and after its first chunk every
  # vehicle's slots fall on one grid of 1 / rate_hz so that they coincide. A batch starts on each
  # vehicle's newest frame (no fresh-frame wait: their cameras are not in phase). false: one
  # vehicle at a time, each in its own slots.
  batch: true
  history:
    frames: 9                    # h (the paper compares 1 and 9)
    stride: 3                    # Delta, in actions (t_data each): 9 x 3 x 0.1 s = 2.4 s of context
  image:
    width: 320                   # frames of another size are refused
    height: 240
    max_future_s: 0.5            # capture stamps this far ahead of our clock are refused
    max_age_s: 1.0               # frames older than this on arrival are refused (stale)
    # The camera's rate at most: pixel buffers for the frames the history keeps at this rate are
    # made ready at start (each ~1 ms of page faults on a small VM, paid once; a faster camera
    # still works, its extra buffers cost that while the history first fills).
    rate_hz: 30
  state_tolerance_s: 0.1         # the state snapshot used must be this close to the newest frame
  sampler:
    steps: 4                     # Euler steps (sigma 0 = noise -> 1 = data; offboard/sampler/.../flow.hpp)
    rtc_beta: 5.0                # RTC guidance weight cap
    seed: 1
  guidance:
    mode: self                   # none | self (the paper's) | rtc (needs the model's VJP) | rtc_hard
    # t_infer in the guidance index arithmetic: 0 = the expected end-to-end latency L
    # (inference.execution below, measured); > 0 a fixed value, e.g. 0.8.
    latency_s: 0.0
    # With execution.plan_ahead the chunk already starts at t_exec: guidance only keeps chunks
    # consistent, over at most this many rows (0: floor(t_infer / t_data), the paper's prefix).
    max_prefix_actions: 1
  execution:
    # Plan each chunk from where the vehicle will be: it starts at t_exec = t_obs + L, from the
    # reference the previously sent chunk sets there (offboard/inference/.../execution.hpp); the
    # tracker switches to it at t_exec. false: planned from the observation, executed from t_obs
    # with the past actions skipped and a blend (the older hand-off).
    plan_ahead: true
    # L, capture -> chunk received onboard: > 0 fixed; 0 = measured from the tracker's
    # LatencyReports (latency/report): this percentile over the last `window` reports
    # plus the margin; latency_initial_s until the first report (generous: a chunk planned for
    # too short a latency arrives late and is refused).
    latency_s: 0.0
    latency_percentile: 95
    latency_margin_s: 0.01
    latency_initial_s: 1.0
    latency_window: 50
    # SITL / tests: hold each chunk this long before publishing it (the next inference runs
    # meanwhile), adding that much end-to-end latency to the live path, e.g. 0.8 - inference.
    hold_chunk_s: 0.0
  model:
    kind: hover                  # hover (built in: brakes to a hover) | worker | learned | expert (SITL, see `expert`)
    emulated_latency_s: 0.0      # SITL: each inference takes at least this long (0.184, 0.8 in the paper)
    worker:
      endpoint: tcp://127.0.0.1:5555
      call_timeout_s: 1.0        # hello / velocity / vjp
      encode_timeout_s: 5.0      # the observation encoder
    learned:                     # the learned policy in process (offboard/learned; aeroact-train exports it)
      checkpoint: ""             # its TorchScript file (policy.pt); relative paths from the working directory
      threads: 1                 # libtorch intra-op threads (the SITL laptop shares its cores with the simulator)
  heartbeat_hz: 5.0

# The privileged SITL expert (inference.model.kind: expert; aeroact-inference-sitl).
expert: !params offboard/expert/include/aeroact/expert/expert.params

clocksync:
  # NTP-style clock offset between the onboard computer (client) and the offboard one (server):
  # aeroact-clocksync --server offboard, --client onboard. The estimate converts the offboard
  # stages of the tracker's LatencyReports and the inference service's frame-age checks
  # (tracker.handoff.use_clock_offset_estimate: t_obs too). services/clocksync.
  rate_hz: 10                    # pings per second
  window_s: 30                   # exchanges kept for the fit
  bins: 8                        # the window's time bins; each keeps its quickest exchange
  step_threshold_s: 0.005        # deviation from the fit that counts towards a clock step
  step_confirmations: 3          # consecutive quick exchanges that confirm one
  max_drift_ppm: 500             # a fitted drift beyond this is the noise of a short window: clamped
  server:
    inject_offset_s: 0.0         # tests/demonstrations: the server's clock pretends to be off by this
    inject_drift_ppm: 0.0
