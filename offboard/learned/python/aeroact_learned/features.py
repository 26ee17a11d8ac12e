"""The model's inputs, computed the same way in training (from the dataset) and in serving
(the C++ service computes them in offboard/learned/src/features.cpp; tests compare both).

- frames: h camera frames, oldest first, stride apart (the service's strided history), each the
  decoded camera frame averaged over 5 x 5 blocks (64 x 48 RGB, uint8);
- proprio: s = [v, a, u_z] at the observation, yaw-aligned local frame (the dataset's obs/proprio);
- plan: where the chunk starts (the service's plan start at t_exec, or the observed state):
  [latency s, dp (3, observation's local frame), dyaw, v (3), a (3) in the plan start's yaw frame];
- tokens: the instruction's words as vocabulary ids (0 padding, 1 unknown), at most MAX_TOKENS.
"""
import math
import re

import numpy as np

MAX_TOKENS = 12
PLAN_DIM = 11

# Every word the dataset's phrasings and the shipped scenarios use; other words map to <unk>.
VOCABULARY = [
    "<pad>", "<unk>", "fly", "go", "to", "the", "find", "search", "for", "head", "follow", "track", "keep", "in",
    "view", "chase", "yellow", "red", "blue", "green", "purple", "white", "orange", "black", "grey", "gray", "brown",
    "pink", "foam", "mat", "cube", "barrel", "crate", "pillar", "box", "cylinder", "ball", "chair", "table", "door",
]


def tokenize(text, vocabulary=VOCABULARY):
    index = {w: i for i, w in enumerate(vocabulary)}
    ids = [index.get(w, 1) for w in re.findall(r"[a-z]+", text.lower())][:MAX_TOKENS]
    return ids + [0] * (MAX_TOKENS - len(ids))


def wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


def rot_z_t(yaw):
    """World -> local (the transpose of Rz(yaw))."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def plan_features(latency_s, obs_position, obs_yaw, plan_position, plan_yaw, plan_velocity, plan_acceleration):
    """The 11 plan features (see the module docstring); world-frame inputs."""
    dp = rot_z_t(obs_yaw) @ (np.asarray(plan_position) - np.asarray(obs_position))
    r = rot_z_t(plan_yaw)
    return np.concatenate([[latency_s], dp, [wrap(plan_yaw - obs_yaw)], r @ np.asarray(plan_velocity),
                           r @ np.asarray(plan_acceleration)]).astype(np.float32)


def history_indices(step, frames, stride):
    """Frame indices of the history ending at `step`, oldest first, repeating frame 0 before the
    episode's start (as the service pads a filling history)."""
    return [max(0, step - stride * (frames - 1 - j)) for j in range(frames)]
