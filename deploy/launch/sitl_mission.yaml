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
log_dir: ${out}
processes:
  # First in, last out: the recording spans the whole flight (flight.mcap: every stack topic).
  - name: recorder
    group: tools
    program: aeroact-record
    implementation: cyclonedds
    args: [--network, loopback, --quiet, -o, "${out}/flight.mcap"]
    on_exit: ignore
    ready_text: aeroact-record ready
  - name: sim
    group: sim
    program: aeroact-sim
    implementation: fastdds
    args: [--network, loopback, --scenario, "${scenario}", --seed, "${seed}", --duration, "${duration}",
           --start-on-mission, --results, "${out}/result.json"]
    on_exit: stop_all       # the episode is over (or the simulator died): the launch ends
    ready_text: aeroact-sim ready
  - name: estimator
    group: onboard
    program: aeroact-estimator
    implementation: cyclonedds
    args: [--network, loopback]
    on_exit: restart
  - name: safety
    group: onboard
    program: aeroact-safety
    implementation: cyclonedds
    # The simulator's world, not a lab room (the fence of the monitor and the tracker).
    config: [deploy/config/sitl_world.yaml]
    args: [--network, loopback]
    on_exit: stop_all       # no flight without the safety monitor
    ready_text: ready
  - name: tracker
    group: onboard
    program: aeroact-tracker
    implementation: cyclonedds
    config: [deploy/config/sitl_world.yaml]
    args: [--network, loopback]
    on_exit: restart
    ready_text: ready
  - name: clocksync-server
    group: offboard
    program: aeroact-clocksync
    implementation: fastdds
    args: [--server, --network, loopback]
    on_exit: restart
  - name: clocksync-client
    group: onboard
    program: aeroact-clocksync
    implementation: cyclonedds
    args: [--client, --network, loopback]
    on_exit: restart
  - name: inference
    group: offboard
    program: aeroact-inference-sitl
    implementation: fastdds
    args: [--network, loopback, --expert, "${scenario}", --rate, "${rate}", {split: "${inference_args}"}]
    on_exit: restart
    ready_text: ready
  - name: latency
    group: tools
    program: aeroact-latency
    implementation: fastdds
    args: [--network, loopback, --plain, --interval, "5", --window, "60"]
    on_exit: ignore
  - name: operator
    group: tools
    program: deploy/operator_mission.sh
    args: ["${instruction}", "${out}/sim.log"]
    on_exit: stop_on_failure  # a refused step ends the launch; success: the simulator ends it
