# The onboard computer of a PX4 aircraft in a motion-capture room (aeroact-launch format): the
# mocap client (NatNet for OptiTrack Motive, or VRPN for Vicon Tracker / Motive), the estimator
# (on PX4's IMU, imu/data), the safety monitor, the tracker, the clock-sync client, the PX4
# bridge (over DDS to PX4's uXRCE-DDS agent) and, with agent=true, the agent itself on the FC's
# serial port. The offboard host runs aeroact-inference and aeroact-clocksync --server (README,
# "Real aircraft"). Props off for the first run.
#   aeroact-launch deploy/launch/onboard_px4.yaml --var mocap_server=192.168.1.10 \
#       --var rigid_body=RaceQuad --var px4_release=1.16 --var hover_throttle=0.32
# For VRPN: --var natnet=false --var vrpn=true. The agent already running (or PX4 SITL's):
# leave agent=false.
name: onboard-px4
variables:
  natnet: "true"                 # OptiTrack Motive over NatNet ...
  vrpn: "false"                  # ... or a VRPN server (Vicon Tracker, Motive)
  mocap_server: 192.168.1.10
  local_address: 0.0.0.0         # this computer's address on the mocap network (NatNet multicast)
  rigid_body: drone0             # the asset's name in Motive / Vicon
  px4_release: "1.16"            # 1.15 or 1.16: topic names and vehicle_status layout
  px4_namespace: ""              # PX4's UXRCE_DDS_NS_IDX / uxrce_dds_client -n; empty: /fmu/...
  agent: "false"                 # start MicroXRCEAgent here on fc_device
  fc_device: /dev/ttyUSB0        # the FC's TELEM port wired to this computer (UXRCE_DDS_CFG)
  fc_baud: "921600"              # SER_TELn_BAUD
  thrust_model: quadratic        # PX4's THR_MDL_FAC = 0 (its default); linear with THR_MDL_FAC = 1
  hover_throttle: "0.35"         # PX4's MPC_THR_HOVER (its hover thrust estimate, in flight logs)
  room: deploy/config/lab_room.yaml
  vehicle: deploy/config/vehicles/cinewhoop35.yaml  # or quad5in.yaml, or yours
  # DDS to the offboard host (deploy/launch/offboard.yaml, the same two values there): default
  # (multicast discovery) on a wired LAN; on WiFi without multicast, unicast with dds_args naming
  # this computer's address and the peers, e.g. "--set transport.interface=192.168.1.20
  # --set transport.peers=[192.168.1.30]" (README, "Two hosts").
  network: default
  dds_args: ""
  out: build/launch/onboard
log_dir: ${out}
processes:
  - name: mocap-natnet
    group: onboard
    program: aeroact-mocap-natnet
    implementation: cyclonedds
    enabled: "${natnet}"
    args: [--network, "${network}", {split: "${dds_args}"},
           --set, "mocap.natnet.server_address=${mocap_server}", --set, "mocap.natnet.local_address=${local_address}",
           --set, "mocap.rigid_bodies=[{name: ${rigid_body}}]"]
    on_exit: restart
    ready_text: ready
  - name: mocap-vrpn
    group: onboard
    program: aeroact-mocap-vrpn
    implementation: cyclonedds
    enabled: "${vrpn}"
    args: [--network, "${network}", {split: "${dds_args}"},
           --set, "mocap.vrpn.server=${mocap_server}", --set, "mocap.rigid_bodies=[{name: ${rigid_body}}]"]
    on_exit: restart
    ready_text: ready
  - name: xrce-agent
    group: onboard
    program: MicroXRCEAgent       # PX4's uXRCE-DDS agent (not a Debian package: build it from eProsima's source)
    enabled: "${agent}"
    args: [serial, --dev, "${fc_device}", -b, "${fc_baud}"]
    on_exit: restart
  - name: fc
    group: onboard
    program: aeroact-fc-px4
    implementation: cyclonedds
    config: ["${vehicle}"]
    args: [--network, "${network}", {split: "${dds_args}"},
           --release, "${px4_release}", --px4-namespace, "${px4_namespace}",
           --set, "fc.thrust.model=${thrust_model}", --set, "fc.thrust.hover_throttle=${hover_throttle}"]
    on_exit: restart
    ready_text: ready
  - name: estimator
    group: onboard
    program: aeroact-estimator
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}]
    config: ["${vehicle}"]
    on_exit: restart
  - name: safety
    group: onboard
    program: aeroact-safety
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}]
    config: ["${vehicle}", "${room}"]
    on_exit: stop_all            # no flight without the safety monitor
    ready_text: ready
    stop_timeout_s: 40           # in the air it lands first (safety.stop_land_timeout_s 30 s)
  - name: tracker
    group: onboard
    program: aeroact-tracker
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}]
    config: ["${vehicle}", "${room}"]
    on_exit: restart
    ready_text: ready
  - name: clocksync-client
    group: onboard
    program: aeroact-clocksync
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}, --client]
    on_exit: restart
