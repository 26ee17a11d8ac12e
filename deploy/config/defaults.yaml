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

trajectory:
  # The action space (paper appendix): p actions per chunk, one per t_data, each the endpoint of
  # a quintic segment of segment_duration seconds in the yaw-aligned local frame.
  num_actions: 24
  t_data: 0.1
  segment_duration: 2.0
  # Reference yaw (the actions carry none): hold | velocity | endpoint (see chunk.hpp).
  yaw_rule: velocity
  yaw_rate_limit: 1.5        # rad/s
  yaw_min_speed: 0.3         # m/s: below it, velocity mode holds the yaw
  yaw_min_distance: 0.3      # m: within it, endpoint mode holds the yaw
  gravity: 9.81
  # A chunk outside these limits is refused with the action and field that broke them.
  limits:
    max_r: 10.0              # m, endpoint distance of one action
    max_v_end: 5.0           # m/s
    max_a_end: 8.0           # m/s^2
    max_speed: 6.0           # m/s, peak along any segment (whole T)
    max_accel: 12.0          # m/s^2
    max_jerk: 80.0           # m/s^3
    samples_per_segment: 64  # peak search resolution
