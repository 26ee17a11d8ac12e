"""The stack's small learned policy: an action-centered flow-matching model trained from
scratch on the demonstrations aeroact-dataset writes, exported to TorchScript for the C++
inference service (aeroact-inference --model learned) or served by the Python worker."""
