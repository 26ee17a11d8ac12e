# Several vehicles in one SITL world (aeroact-launch format: deploy/launch/README.md), one
# inference service serving them all: per vehicle of ${vehicles} (for_each: ${each} its
# namespace, ${index} its id, as in the fleet file) a simulator sharing the world of ${fleet}
# (each sees the others: collisions, camera), the onboard set (estimator, safety monitor,
# tracker, clock-sync client) and the operator's script; once: the recorder, the clock-sync
# server answering every vehicle, the inference service (batched model calls) and the latency
# view of every vehicle. deploy/fly_fleet.sh runs it.
name: sitl-fleet
variables:
  fleet: deploy/scenarios/fleet_search.yaml
  scenario: deploy/scenarios/search_yellow_mat.yaml  # the fleet file's scenario (the expert plans in it)
  vehicles: drone0 drone1 drone2    # namespaces, in the fleet file's id order (id = position)
  seed: "1"
  duration: "25"
  rate: "2"                         # inference Hz per vehicle
  inference_config: deploy/config/sitl_fleet.yaml   # inference.vehicles: the same vehicles
  inference_args: ""
  network: loopback
  dds_args: ""
  out: build/launch/sitl-fleet
log_dir: ${out}
environment:
  AEROACT_OPERATOR_DDS: "--network ${network} ${dds_args}"
processes:
  - name: recorder
    group: tools
    program: aeroact-record
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}, --quiet, -o, "${out}/flight.mcap",
           {each: "${vehicles}", args: [--namespace, "${each}"]}]
    on_exit: ignore
    ready_text: aeroact-record ready
  - name: sim-${each}
    for_each: "${vehicles}"
    group: sim
    program: aeroact-sim
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --set, "transport.namespace=${each}", --vehicle-id, "${index}",
           --fleet, "${fleet}", --seed, "${seed}", --duration, "${duration}", --start-on-mission,
           --results, "${out}/result-${each}.json"]
    on_exit: stop_all_after_last  # each ends once its vehicle has landed; the last one ends the launch
    ready_text: aeroact-sim ready
  - name: estimator-${each}
    for_each: "${vehicles}"
    group: onboard
    program: aeroact-estimator
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}, --set, "transport.namespace=${each}", --vehicle-id, "${index}"]
    on_exit: restart
  - name: safety-${each}
    for_each: "${vehicles}"
    group: onboard
    program: aeroact-safety
    implementation: cyclonedds
    config: [deploy/config/sitl_world.yaml]
    args: [--network, "${network}", {split: "${dds_args}"}, --set, "transport.namespace=${each}", --vehicle-id, "${index}"]
    on_exit: stop_all         # no flight without the safety monitor
    ready_text: ready
    stop_timeout_s: 40
  - name: tracker-${each}
    for_each: "${vehicles}"
    group: onboard
    program: aeroact-tracker
    implementation: cyclonedds
    config: [deploy/config/sitl_world.yaml]
    args: [--network, "${network}", {split: "${dds_args}"}, --set, "transport.namespace=${each}", --vehicle-id, "${index}"]
    on_exit: restart
    ready_text: ready
  - name: clocksync-server
    group: offboard
    program: aeroact-clocksync
    implementation: fastdds
    args: [--server, --network, "${network}", {split: "${dds_args}"}, {each: "${vehicles}", args: [--namespace, "${each}"]}]
    on_exit: restart
  - name: clocksync-${each}
    for_each: "${vehicles}"
    group: onboard
    program: aeroact-clocksync
    implementation: cyclonedds
    args: [--client, --network, "${network}", {split: "${dds_args}"}, --set, "transport.namespace=${each}",
           --vehicle-id, "${index}"]
    on_exit: restart
  - name: inference
    group: offboard
    program: aeroact-inference-sitl
    implementation: fastdds
    config: ["${inference_config}"]
    args: [--network, "${network}", {split: "${dds_args}"}, --expert, "${scenario}", --rate, "${rate}", {split: "${inference_args}"}]
    on_exit: restart
    ready_text: ready
  - name: latency
    group: tools
    program: aeroact-latency
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --plain, --interval, "5", --window, "60",
           {each: "${vehicles}", args: [--namespace, "${each}"]}]
    on_exit: ignore
  - name: operator-${each}
    for_each: "${vehicles}"
    group: tools
    program: deploy/operator_mission.sh
    args: [--vehicle, "${each}:${index}", "-", "${out}/sim-${each}.log"]
    on_exit: stop_on_failure
