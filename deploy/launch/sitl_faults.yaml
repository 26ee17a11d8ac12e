# The stack of the SITL mission without its tools (no recorder, latency view, clock sync or
# operator script): what aeroact-faults flies with one fault injected (tools/faults). The
# operator is aeroact-faults itself, over DDS. Override variables with --var.
name: sitl-faults
variables:
  scenario: deploy/scenarios/search_yellow_mat.yaml
  seed: "1"
  duration: "12"            # s of episode after the mission start
  rate: "2"                 # inference Hz
  out: build/faults/run
  sim_args: ""              # extra aeroact-sim arguments (fault injection: --mocap-dropout AT:S)
  estimator_on_exit: restart
  safety_on_exit: stop_all  # ignore: see what the flight controller does without the monitor
  tracker_on_exit: restart
  inference_on_exit: restart
  # 3 s: the fault runner stops its launcher after judging a case (and SIGKILLs it after 10 s,
  # which would orphan a monitor still landing); a case in which the launch stops itself while
  # airborne gives the monitor the mission files' 40 s to land first.
  safety_stop_timeout: "3"
log_dir: ${out}
processes:
  - name: sim
    group: sim
    program: aeroact-sim
    implementation: fastdds
    args: [--network, loopback, --scenario, "${scenario}", --seed, "${seed}", --duration, "${duration}",
           --start-on-mission, --results, "${out}/result.json", {split: "${sim_args}"}]
    on_exit: stop_all
    ready_text: aeroact-sim ready
  - name: estimator
    group: onboard
    program: aeroact-estimator
    implementation: cyclonedds
    args: [--network, loopback]
    on_exit: ${estimator_on_exit}
  - name: safety
    group: onboard
    program: aeroact-safety
    implementation: cyclonedds
    config: [deploy/config/sitl_world.yaml]
    args: [--network, loopback]
    on_exit: ${safety_on_exit}
    ready_text: ready
    stop_timeout_s: ${safety_stop_timeout}
  - name: tracker
    group: onboard
    program: aeroact-tracker
    implementation: cyclonedds
    config: [deploy/config/sitl_world.yaml]
    args: [--network, loopback]
    on_exit: ${tracker_on_exit}
    ready_text: ready
  - name: inference
    group: offboard
    program: aeroact-inference-sitl
    implementation: fastdds
    args: [--network, loopback, --expert, "${scenario}", --rate, "${rate}"]
    on_exit: ${inference_on_exit}
    ready_text: ready
