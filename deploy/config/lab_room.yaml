# A motion-capture room for the real aircraft (deploy/launch/onboard_betaflight.yaml): the fence
# of the safety monitor and the tracker (both read safety.triggers.geofence). Measure yours: the
# box is the volume the cameras cover well, less the vehicle's stopping distance; z = 0 is
# Motive's / Vicon's ground plane.
safety:
  triggers:
    geofence:
      min: [-2.5, -2.5, -0.5]
      max: [2.5, 2.5, 2.5]
      min_height: 0.25
