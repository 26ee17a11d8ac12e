"""The policy network: an action-centered flow-matching model, small enough to train on a CPU.

encode(frames, proprio, plan, tokens) -> context     (once per observation)
velocity(context, x, sigma) -> v                     (4 Euler steps, the service's sampler)

Frames (B, h, 48, 64, 3) uint8 go through one convolutional encoder each (shared weights, trained
from scratch), are tagged with their slot and fused by an MLP; proprioception, the plan start and
the instruction (mean of word embeddings) have their own MLPs (hidden 128 / 256, the paper's
sizes); the action head is an MLP over the noisy chunk x (24 x 9, the sampler's space: raw
actions, unit Gaussian noise), the flow time sigma and the context that predicts the clean
chunk, from which the velocity follows (velocity()). Training's optional
consequence head predicts the encoder features of the next 8 frames (stride apart) from the
context and the clean chunk (the paper's future-frame supervision, never used at inference).

Time convention (offboard/sampler/flow.hpp): sigma = 0 noise, 1 data, x_sigma = (1 - sigma) x0 +
sigma a, v estimates a - x0.
"""
import math
from typing import Dict

import torch
from torch import nn

from .features import MAX_TOKENS, PLAN_DIM, VOCABULARY


def _mlp(sizes, last_activation=False):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2 or last_activation:
            layers.append(nn.SiLU())
    return nn.Sequential(*layers)


class FrameEncoder(nn.Module):
    """64 x 48 RGB -> a feature vector (4 strided convolutions)."""

    def __init__(self, features: int = 128):
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv2d(3, 16, 5, stride=2, padding=2), nn.SiLU(),
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.SiLU(),
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.SiLU(),
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.SiLU(),
        )
        self.out = nn.Linear(32 * 3 * 4, features)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        # images: (N, 48, 64, 3) uint8
        x = images.permute(0, 3, 1, 2).float() / 255.0 - 0.5
        return self.out(self.conv(x).flatten(1))


class Policy(nn.Module):
    def __init__(self, history: int = 9, stride: int = 3, num_actions: int = 24, action_dim: int = 9,
                 frame_features: int = 128, context: int = 256, future_frames: int = 8):
        super().__init__()
        self.history = history
        self.stride = stride
        self.num_actions = num_actions
        self.action_dim = action_dim
        self.future_frames = future_frames
        self.frame_features = frame_features
        self.frame_encoder = FrameEncoder(frame_features)
        self.slot = nn.Parameter(torch.zeros(history, frame_features))
        self.vision = _mlp([history * frame_features, 256, context], last_activation=True)
        self.proprio = _mlp([9, 128, 128], last_activation=True)
        self.plan = _mlp([PLAN_DIM, 128, 128], last_activation=True)
        self.words = nn.Embedding(len(VOCABULARY), 64, padding_idx=0)
        self.language = _mlp([64, 128, 128], last_activation=True)
        self.fuse = _mlp([context + 128 + 128 + 128, 256, context], last_activation=True)
        chunk = num_actions * action_dim
        self.action_in = _mlp([chunk, 256, 256], last_activation=True)
        self.sigma_in = _mlp([32, 128, 128], last_activation=True)
        self.action_out = _mlp([256 + 128 + context, 512, 256, chunk])
        self.consequence = _mlp([context + 256, 256, future_frames * frame_features])

    def _sigma_embedding(self, sigma: torch.Tensor) -> torch.Tensor:
        half = 16
        freqs = torch.exp(torch.arange(half, dtype=torch.float32, device=sigma.device) * (-math.log(1000.0) / half))
        angles = sigma.float().unsqueeze(1) * 1000.0 * freqs.unsqueeze(0)
        return self.sigma_in(torch.cat([torch.sin(angles), torch.cos(angles)], dim=1))

    @torch.jit.export
    def encode(self, frames: torch.Tensor, proprio: torch.Tensor, plan: torch.Tensor,
               tokens: torch.Tensor) -> torch.Tensor:
        b = frames.shape[0]
        f = self.frame_encoder(frames.reshape(b * self.history, 48, 64, 3)).reshape(b, self.history, -1)
        vision = self.vision((f + self.slot.unsqueeze(0)).reshape(b, -1))
        mask = (tokens > 0).float().unsqueeze(2)
        words = (self.words(tokens) * mask).sum(1) / mask.sum(1).clamp(min=1.0)
        return self.fuse(torch.cat([vision, self.proprio(proprio), self.plan(plan), self.language(words)], dim=1))

    @torch.jit.export
    def denoise_cartesian(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        """The clean chunk's estimate with each endpoint as local x, y, z (not r, theta, psi)."""
        b = x.shape[0]
        h = torch.cat([self.action_in(x.reshape(b, -1)), self._sigma_embedding(sigma), context], dim=1)
        return self.action_out(h).reshape(b, self.num_actions, self.action_dim)

    @torch.jit.export
    def denoise(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        """The clean chunk's estimate E[a | x_sigma, context] in the action layout."""
        return to_polar(self.denoise_cartesian(context, x, sigma))

    @torch.jit.export
    def velocity(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        # On the interpolant a - x0 = (a - x_sigma) / (1 - sigma): the network predicts the clean
        # chunk and the velocity follows exactly (a plain MLP that had to output a - x0 itself
        # must learn the identity on x to cancel the noise, and left ~0.7 of it in the samples).
        # 1 - sigma is bounded below for sigma -> 1; the sampler's steps stop at 0.75.
        return (self.denoise(context, x, sigma) - x) / (1.0 - sigma).clamp(min=0.05).reshape(-1, 1, 1)

    def consequences(self, context: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        b = actions.shape[0]
        h = torch.cat([context, self.action_in(actions.reshape(b, -1))], dim=1)
        return self.consequence(h).reshape(b, self.future_frames, self.frame_features)

    def forward(self, frames: torch.Tensor, proprio: torch.Tensor, plan: torch.Tensor, tokens: torch.Tensor,
                x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        return self.velocity(self.encode(frames, proprio, plan, tokens), x, sigma)

    def config(self) -> Dict[str, int]:
        return {"history": self.history, "stride": self.stride, "num_actions": self.num_actions,
                "action_dim": self.action_dim, "frame_features": self.frame_features,
                "future_frames": self.future_frames}


# The endpoint is regressed in Cartesian coordinates: a third of the labels are hovers (r ~ 0)
# whose theta and psi are arbitrary (psi near +-pi as often as near 0), and psi wraps at +-pi, so
# a regression on (r, theta, psi) averaged the heading away and the model never turned.
def to_cartesian(a: torch.Tensor) -> torch.Tensor:
    r, th, psi = a[..., 0], a[..., 1], a[..., 2]
    xyz = torch.stack([r * torch.cos(th) * torch.cos(psi), r * torch.cos(th) * torch.sin(psi), r * torch.sin(th)], -1)
    return torch.cat([xyz, a[..., 3:]], -1)


def to_polar(c: torch.Tensor) -> torch.Tensor:
    x, y, z = c[..., 0], c[..., 1], c[..., 2]
    rho2 = x * x + y * y + 1e-12  # keeps the gradient finite at the origin
    r = torch.sqrt(rho2 + z * z)
    th = torch.atan2(z, torch.sqrt(rho2))
    psi = torch.atan2(y, x + 1e-9)
    return torch.cat([torch.stack([r, th, psi], -1), c[..., 3:]], -1)


def sample(policy: Policy, context: torch.Tensor, noise: torch.Tensor, steps: int = 4) -> torch.Tensor:
    """The sampler's Euler steps (unguided), for tests and offline checks."""
    x = noise
    for i in range(steps):
        sigma = torch.full((x.shape[0],), i / steps)
        x = x + policy.velocity(context, x, sigma) / steps
    return x
