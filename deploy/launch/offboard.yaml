# The offboard host (the GPU workstation) of a real aircraft, the ground's share of a flight
# (aeroact-launch format): the model worker (a Python process serving the model over ZeroMQ),
# the inference service on it, the clock-sync server, the recorder and the latency view. The
# onboard computer runs onboard_betaflight.yaml or onboard_px4.yaml with the same network
# variables; the operator's aeroact-operator runs where the pilot sits (README, "Real aircraft").
#   aeroact-launch deploy/launch/offboard.yaml --var network=unicast \
#       --var "dds_args=--set transport.interface=192.168.1.30 --set transport.peers=[192.168.1.20]"
# Bring-up without a model: --var model=hover --var worker=false (brakes to a hover).
name: offboard
variables:
  model: worker                  # worker | hover (no learned model)
  worker: "true"                 # start the model worker here (model=worker)
  worker_module: aeroact_worker.example   # python3 -m MODULE --endpoint ENDPOINT
  worker_endpoint: tcp://127.0.0.1:5555
  rate: "2"                      # inference Hz per vehicle (the paper flies 1 / 2 / 5)
  guidance: self                 # none | self | rtc | rtc_hard
  inference_args: ""             # more aeroact-inference arguments (words), e.g. "--config fleet.yaml"
  # DDS across the two hosts: default (multicast discovery) on a wired LAN; on WiFi without
  # multicast, unicast with dds_args naming this host's address and the peers (both hosts).
  network: default
  dds_args: ""
  record: "true"                 # the flight, every stack topic, in ${out}/flight.mcap
  out: build/launch/offboard
log_dir: ${out}
environment:
  PYTHONPATH: build/python       # the aeroact_worker package (the build tree's copy)
processes:
  - name: recorder
    group: tools
    program: aeroact-record
    implementation: cyclonedds
    enabled: "${record}"
    args: [--network, "${network}", {split: "${dds_args}"}, --quiet, -o, "${out}/flight.mcap"]
    on_exit: ignore
    ready_text: aeroact-record ready
  - name: clocksync-server
    group: offboard
    program: aeroact-clocksync
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --server]
    on_exit: restart
    ready_text: ready
  - name: model-worker
    group: offboard
    program: /usr/bin/python3
    enabled: "${worker}"
    args: [-m, "${worker_module}", --endpoint, "${worker_endpoint}"]
    on_exit: restart
  - name: inference
    group: offboard
    program: aeroact-inference
    implementation: fastdds
    args: [--network, "${network}", {split: "${dds_args}"}, --set, "inference.model.kind=${model}",
           --set, "inference.model.worker.endpoint=${worker_endpoint}", --rate, "${rate}", --guidance, "${guidance}",
           {split: "${inference_args}"}]
    on_exit: restart             # the onboard heartbeat failsafe holds meanwhile
    ready_text: ready
  - name: latency
    group: tools
    program: aeroact-latency
    implementation: cyclonedds
    args: [--network, "${network}", {split: "${dds_args}"}, --plain, --report, "${out}/latency"]
    on_exit: ignore
