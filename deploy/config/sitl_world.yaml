# The simulator's world (deploy/scenarios), for the processes that fence it: the safety monitor
# and the tracker (deploy/launch/sitl_mission.yaml). Its tracking corridors run up to 40 m from
# the start; the default fence (+-15 m) is a motion-capture room's. The floor is z = 0 in both.
safety:
  triggers:
    geofence:
      min: [-45.0, -45.0, -1.0]
      max: [45.0, 45.0, 4.0]
