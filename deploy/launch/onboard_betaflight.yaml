# The onboard computer of a Betaflight aircraft in a motion-capture room (aeroact-launch format):
# the mocap client (NatNet for OptiTrack Motive, or VRPN for Vicon Tracker / Motive), the
# estimator (on the FC's IMU), the safety monitor, the tracker, the clock-sync client and the MSP
# bridge to the flight controller. The offboard host runs aeroact-inference and
# aeroact-clocksync --server (README, "Real aircraft"). Props off for the first run.
#   aeroact-launch deploy/launch/onboard_betaflight.yaml --var mocap_server=192.168.1.10 \
#       --var rigid_body=RaceQuad --var fc_device=/dev/ttyACM0
# For VRPN: --var natnet=false --var vrpn=true.
name: onboard-betaflight
variables:
  natnet: "true"                 # OptiTrack Motive over NatNet ...
  vrpn: "false"                  # ... or a VRPN server (Vicon Tracker, Motive)
  mocap_server: 192.168.1.10
  local_address: 0.0.0.0         # this computer's address on the mocap network (NatNet multicast)
  rigid_body: drone0             # the asset's name in Motive / Vicon
  fc_device: /dev/ttyACM0        # the FC's MSP port, or tcp:HOST:PORT (Betaflight SITL)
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
  - name: fc
    group: onboard
    program: aeroact-fc-msp
    implementation: cyclonedds
    config: ["${vehicle}"]
    args: [--network, "${network}", {split: "${dds_args}"}, --device, "${fc_device}"]
    on_exit: restart             # its link went away (exit 4): reopen it (a replugged USB)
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
