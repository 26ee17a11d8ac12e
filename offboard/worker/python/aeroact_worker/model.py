"""The model interface a worker serves, and the observation it receives."""
from dataclasses import dataclass, field
from typing import Any, List

import numpy as np


@dataclass
class Frame:
    stamp_ns: int
    width: int
    height: int
    jpeg: bytes  # decode with e.g. cv2.imdecode or PIL when the model needs pixels


@dataclass
class PlanStart:
    """Where and when the chunk will start (the service's prediction of the reference at t_exec)."""
    t_exec_ns: int
    position: np.ndarray      # (3,) world
    velocity: np.ndarray      # (3,) world
    acceleration: np.ndarray  # (3,) world
    yaw: float


@dataclass
class Observation:
    vehicle_id: int
    t_obs_ns: int
    frames: List[Frame]            # h frames, oldest first
    padded: int                    # leading frames repeated while the history fills
    proprioception: np.ndarray     # (9,) s = [v, a, u_z], yaw-aligned local frame
    position: np.ndarray           # (3,) world
    orientation: np.ndarray        # (4,) w x y z, world
    velocity: np.ndarray           # (3,) world
    acceleration: np.ndarray       # (3,) world
    instruction: str = ""
    task_kind: int = 0
    plan: Any = None               # PlanStart, or None: planned from the observed state


class Model:
    """Subclass and override encode() and velocity() (and vjp() with supports_vjp = True).

    The service batches the vehicles whose inference slots coincide: a model that can evaluate
    several at once (one GPU forward pass) overrides encode_batch / velocity_batch / vjp_batch;
    the defaults call the single forms in turn."""

    model_id = "unnamed-model"
    supports_vjp = False
    num_actions = 24
    action_dim = 9

    def encode(self, obs: Observation) -> Any:
        raise NotImplementedError

    def velocity(self, context: Any, x: np.ndarray, sigma: float) -> np.ndarray:
        raise NotImplementedError

    def vjp(self, context: Any, x: np.ndarray, sigma: float, cotangent: np.ndarray) -> np.ndarray:
        raise NotImplementedError("this model provides no vector-Jacobian product")

    def encode_batch(self, observations: List[Observation]) -> List[Any]:
        return [self.encode(o) for o in observations]

    def velocity_batch(self, contexts: List[Any], xs: List[np.ndarray], sigma: float) -> List[np.ndarray]:
        return [self.velocity(c, x, sigma) for c, x in zip(contexts, xs)]

    def vjp_batch(self, contexts: List[Any], xs: List[np.ndarray], sigma: float,
                  cotangents: List[np.ndarray]) -> List[np.ndarray]:
        return [self.vjp(c, x, sigma, e) for c, x, e in zip(contexts, xs, cotangents)]
