# The default airframe (defaults.yaml's vehicle section: a 3.5-inch cinewhoop, 0.6 kg), named for
# launch files that take a vehicle config. Measure and override what differs on yours (mass!).
vehicle:
  name: cinewhoop35
