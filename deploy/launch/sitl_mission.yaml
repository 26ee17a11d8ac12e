# One SITL mission of the full stack, every component its own process (aeroact-launch format:
# deploy/launch/README.md). deploy/fly_mission.sh runs it; override variables with --var.
name: sitl-mission
variables:
  scenario: deploy/scenarios/search_yellow_mat.yaml
  instruction: fly to the yellow foam mat
  seed: "1"
  duration: "25"            # s of episode after the mission start
  rate: "2"                 # inference Hz
  out: build/launch/sitl-mission
  inference_args: ""        # extra aeroact-inference-sitl arguments, e.g. "--guidance rtc" (words)
  # Mocap as in a room with OptiTrack: the simulator's poses go out as NatNet (aeroact-natnet-server,
  # the mocap PC) and come back through aeroact-mocap-natnet (onboard) instead of straight over DDS.
  natnet: "false"
  natnet_port: "1510"       # its command port; the data port is the next one
  natnet_data_port: "1511"
  sim_args: ""              # extra aeroact-sim arguments (words)
  # Its DDS network, the same for every process (README, "Two hosts"): loopback on one machine;
  # unicast with dds_args "--set transport.interface=A --set transport.peers=[B,C]" across
  # hosts, each host starting its own groups (--group sim --group onboard | --group offboard --group tools).
  network: loopback
  dds_args: ""
  sim_log: build/launch/sitl-mission/sim.log  # where the operator sees the episode end (the sim's host)
log_dir: ${out}
environment:
  AEROACT_OPERATOR_DDS: "--network ${network} ${dds_args}"  # deploy/operator_mission.sh's aeroact-operator
processes:
  # First in, last out: the recording spans the whole flight (flight.mcap: every stack topic).
  - name: recorder
    group: tools
    program: aeroact-record
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}, --quiet, -o, "${out}/flight.mcap"]
    on_exit: ignore
    ready_text: aeroact-record ready
  - name: natnet-server
    group: sim
    program: aeroact-natnet-server
    implementation: fastdds
    enabled: "${natnet}"
    args: [--network, "${network}", {split: "${dds_args}"}, --from-dds, --body, "drone0:1:drone0", --topic, sim/mocap_pose,
           --port, "${natnet_port}", --data-port, "${natnet_data_port}", --clock-offset, "-3600"]
    on_exit: stop_all
    ready_text: aeroact-natnet-server ready
  - name: natnet-client
    group: onboard
    program: aeroact-mocap-natnet
    implementation: cyclonedds
    enabled: "${natnet}"
    args: [--network, "${network}", {split: "${dds_args}"}, --set, mocap.natnet.local_address=127.0.0.1,
           --set, "mocap.natnet.command_port=${natnet_port}", --set, "mocap.natnet.data_port=${natnet_data_port}",
           --set, "mocap.rigid_bodies=[{name: drone0, namespace: drone0}]"]
    on_exit: stop_all       # no flight without mocap
    ready_text: aeroact-mocap-natnet ready
  - name: sim
    group: sim
    program: aeroact-sim
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --scenario, "${scenario}", --seed, "${seed}", --duration, "${duration}",
           --start-on-mission, --results, "${out}/result.json", {split: "${sim_args}"}]
    on_exit: stop_all       # the episode is over (or the simulator died): the launch ends
    ready_text: aeroact-sim ready
  - name: estimator
    group: onboard
    program: aeroact-estimator
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}]
    on_exit: restart
  - name: safety
    group: onboard
    program: aeroact-safety
    implementation: cyclonedds
    # The simulator's world, not a lab room (the fence of the monitor and the tracker).
    config: [deploy/config/sitl_world.yaml]
    args: [--network, "${network}", {split: "${dds_args}"}]
    on_exit: stop_all       # no flight without the safety monitor
    ready_text: ready
    stop_timeout_s: 40           # in the air it lands first (safety.stop_land_timeout_s 30 s)
  - name: tracker
    group: onboard
    program: aeroact-tracker
    implementation: cyclonedds
    config: [deploy/config/sitl_world.yaml]
    args: [--network, "${network}", {split: "${dds_args}"}]
    on_exit: restart
    ready_text: ready
  - name: clocksync-server
    group: offboard
    program: aeroact-clocksync
    implementation: fastdds
    args: [--server, --network, "${network}", {split: "${dds_args}"}]
    on_exit: restart
  - name: clocksync-client
    group: onboard
    program: aeroact-clocksync
    implementation: cyclonedds
    args: [--client, --network, "${network}", {split: "${dds_args}"}]
    on_exit: restart
  - name: inference
    group: offboard
    program: aeroact-inference-sitl
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --expert, "${scenario}", --rate, "${rate}", {split: "${inference_args}"}]
    on_exit: restart
    ready_text: ready
  - name: latency
    group: tools
    program: aeroact-latency
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --plain, --interval, "5", --window, "60"]
    on_exit: ignore
  - name: operator
    group: tools
    program: deploy/operator_mission.sh
    args: ["${instruction}", "${sim_log}"]
    on_exit: stop_on_failure  # a refused step ends the launch; success: the simulator ends it
