"""The demonstrations aeroact-dataset wrote (HDF5, robomimic's layout), in memory, as training
samples: for step t of an episode and a latency of k steps, the frames up to t, the proprioception
at t, the plan start at t + k and the label of step t + k (the chunk flown from there)."""
import random

import h5py
import numpy as np

from .features import history_indices, plan_features, tokenize


class Episode:
    def __init__(self, name, group, images=True):
        """images False leaves self.images None (a frozen encoder's cached features stand in for
        them; load_images reads them later)."""
        obs = group["obs"]
        self.name = name
        self.demo = name  # its group in the file (name may be prefixed with the file's)
        self.task = group.attrs["task"]
        self.instruction = group.attrs["instruction"]
        if isinstance(self.instruction, bytes):
            self.instruction = self.instruction.decode()
        if isinstance(self.task, bytes):
            self.task = self.task.decode()
        self.images = obs["camera_rgb"][()] if images else None  # (n, 48, 64, 3) uint8
        self.proprio = obs["proprio"][()].astype(np.float32)
        self.position = obs["position"][()]
        self.velocity = obs["velocity"][()]
        self.acceleration = obs["acceleration"][()]
        self.yaw = obs["yaw"][()]
        self.perturbed = obs["perturbed"][()].astype(bool)
        # The target's image position (in view, x, y), privileged: an auxiliary label only
        # (datasets written before it have none).
        self.target_image = obs["target_image"][()].astype(np.float32) if "target_image" in obs else None
        self.actions = group["actions"][()].astype(np.float32)  # (n, p, 9)
        self.tokens = np.array(tokenize(self.instruction), dtype=np.int64)
        n = len(self.proprio)
        # A label is usable unless a perturbed chunk is flown in its first 0.5 s (it would teach
        # the noise; the states after the noise, and the recoveries, are kept).
        bad = np.zeros(n, dtype=bool)
        for s in np.nonzero(self.perturbed)[0]:
            bad[max(0, s - 5):s + 1] = True
        self.usable = ~bad

    def __len__(self):
        return len(self.proprio)


def load(path, keep_collided=False, images=True):
    """The complete demos (an interrupted one, demo_k.partial, is not); demos that ended in a
    collision are left out unless keep_collided (meta["collided"] lists them). images False: the
    episodes without their frames (see Episode)."""
    with h5py.File(path, "r") as f:
        data = f["data"]
        names = sorted((k for k in data.keys() if k.startswith("demo_") and not k.endswith(".partial")),
                       key=lambda k: int(k[5:]))
        meta = {k: data.attrs[k] for k in data.attrs.keys()}
        collided = [k for k in names if int(data[k].attrs.get("collided", 0))]
        meta["collided"] = collided
        return [Episode(k, data[k], images) for k in names if keep_collided or k not in collided], meta


def load_images(path, episodes):
    """Reads the frames of episodes loaded from path without them."""
    with h5py.File(path, "r") as f:
        for ep in episodes:
            ep.images = f["data"][ep.demo]["obs"]["camera_rgb"][()]


def split(episodes, val_fraction, seed):
    """Train / validation by episode (seeded), never by step."""
    order = list(range(len(episodes)))
    random.Random(seed).shuffle(order)
    n_val = max(1, int(round(val_fraction * len(episodes)))) if len(episodes) > 1 else 0
    val = sorted(order[:n_val])
    return [episodes[i] for i in order[n_val:]], [episodes[i] for i in val]


class Sampler:
    def __init__(self, episodes, history, stride, future_frames=8, max_latency_steps=8, seed=0, t_data=0.1,
                 features=False, turn_weight=0.0, task_balance=False):
        """features: batches carry the frames' encoder features (Episode.features, set by the
        trainer for a frozen encoder) under "features" instead of the images under "frames".
        turn_weight: a label is drawn with weight 1 + turn_weight * |lateral endpoint of its first
        action| / 0.3 m, so the few steps that decide where to turn (a search's first chunks, a
        recovery) are not drowned by the many that fly straight on or hover.
        task_balance: each task's labels together are drawn as often as every other task's (files
        of search-only DAgger episodes would otherwise crowd out the tracking steps)."""
        self.episodes = episodes
        self.features = features
        self.history, self.stride, self.future = history, stride, future_frames
        self.max_k = max_latency_steps
        self.t_data = t_data
        self.rng = np.random.default_rng(seed)
        # (episode, step) of every usable label.
        self.index = [(e, s) for e, ep in enumerate(episodes) for s in np.nonzero(ep.usable)[0]]
        self.has_target_image = all(ep.target_image is not None for ep in episodes)
        if not self.index:
            raise ValueError("no usable training sample in these episodes")
        self.weights = None
        w = np.ones(len(self.index))
        if turn_weight > 0:
            w *= np.array([1.0 + turn_weight * abs(lateral_endpoint(episodes[e].actions[s][0])) / 0.3
                           for e, s in self.index])
        if task_balance:
            tasks = np.array([episodes[e].task for e, _ in self.index])
            for task in np.unique(tasks):
                mine = tasks == task
                w[mine] /= w[mine].sum()
        if turn_weight > 0 or task_balance:
            self.weights = w / w.sum()

    def __len__(self):
        return len(self.index)

    def picks(self, size):
        """size draws of self.index positions (uniform, or by the weights)."""
        if self.weights is None:
            return self.rng.integers(0, len(self.index), size)
        return self.rng.choice(len(self.index), size, p=self.weights)

    def batch(self, size, with_frames=True):
        """size samples; with_frames False leaves out "frames"/"features" and "future" (the draws,
        and so every later batch, stay the same)."""
        picks = self.picks(size)
        frames, future, proprio, plan, tokens, actions, target_image = [], [], [], [], [], [], []
        for p in picks:
            e, label_step = self.index[p]
            ep = self.episodes[e]
            # The observation is k steps before the label's start (k = 0 .. max latency).
            k = int(self.rng.integers(0, min(self.max_k, label_step) + 1))
            t = label_step - k
            if with_frames:
                source = ep.features if self.features else ep.images
                frames.append(source[history_indices(t, self.history, self.stride)])
                future.append(source[[min(len(ep) - 1, t + self.stride * (j + 1)) for j in range(self.future)]])
            proprio.append(ep.proprio[t])
            plan.append(plan_of(ep, t, label_step, k * self.t_data))
            tokens.append(ep.tokens)
            actions.append(ep.actions[label_step])
            if self.has_target_image:
                target_image.append(ep.target_image[t])  # of the newest frame
        out = {"proprio": np.stack(proprio), "plan": np.stack(plan), "tokens": np.stack(tokens),
               "actions": np.stack(actions)}
        if self.has_target_image:
            out["target_image"] = np.stack(target_image)
        if with_frames:
            out["features" if self.features else "frames"] = np.stack(frames)
            out["future"] = np.stack(future)
        return out


def lateral_endpoint(action):
    """y of an action's endpoint in its local frame: r cos(theta) sin(psi)."""
    return float(action[0] * np.cos(action[1]) * np.sin(action[2]))


def plan_of(ep, t, start, latency_s):
    return plan_features(latency_s, ep.position[t], ep.yaw[t], ep.position[start], ep.yaw[start],
                         ep.velocity[start], ep.acceleration[start])
