# The inference service of deploy/launch/sitl_fleet.yaml: one process for the three vehicles of
# deploy/scenarios/fleet_search.yaml (their namespaces and ids), batched when their slots coincide.
inference:
  vehicles:
    - {id: 0, namespace: drone0}
    - {id: 1, namespace: drone1}
    - {id: 2, namespace: drone2}
