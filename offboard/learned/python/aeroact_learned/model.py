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


def mean_of_words(embedded: torch.Tensor, tokens: torch.Tensor) -> torch.Tensor:
    """The instruction as the mean of its words' embeddings (B, MAX_TOKENS, D) -> (B, D), the
    padding (token id 0) left out."""
    mask = (tokens > 0).float().unsqueeze(2)
    return (embedded * mask).sum(1) / mask.sum(1).clamp(min=1.0)


class SpatialSoftmax(nn.Module):
    """Each channel's expected image position under a softmax of its activations (keypoints):
    the bearing of a salient object becomes two numbers a linear layer can read."""

    def __init__(self, height: int, width: int):
        super().__init__()
        ys, xs = torch.meshgrid(torch.linspace(-1.0, 1.0, height), torch.linspace(-1.0, 1.0, width), indexing="ij")
        self.register_buffer("grid_x", xs.reshape(-1))
        self.register_buffer("grid_y", ys.reshape(-1))

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        n, c = features.shape[0], features.shape[1]
        weights = torch.softmax(features.reshape(n, c, -1), dim=2)
        return torch.cat([(weights * self.grid_x).sum(2), (weights * self.grid_y).sum(2)], dim=1)


class FrameEncoder(nn.Module):
    """64 x 48 RGB and the instruction -> a feature vector: keypoints (spatial softmax at 16 x 12)
    and a coarse appearance map (3 x 4), from convolutions trained from scratch. The instruction
    scales and shifts the keypoint maps (FiLM): which object a keypoint follows depends on the
    words (the red cube, not the blue barrel beside it)."""

    def __init__(self, features: int = 128, keypoints: int = 32, vocabulary: int = len(VOCABULARY)):
        super().__init__()
        self.keypoint_count = keypoints
        self.film_words = nn.Embedding(vocabulary, 32, padding_idx=0)
        self.film = nn.Linear(32, 2 * keypoints)
        nn.init.zeros_(self.film.weight)  # starts as the identity
        nn.init.zeros_(self.film.bias)
        self.stem = nn.Sequential(
            nn.Conv2d(3, 16, 5, stride=2, padding=2), nn.SiLU(),
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.SiLU(),
        )
        self.keypoint_maps = nn.Conv2d(32, keypoints, 3, padding=1)
        self.keypoints = SpatialSoftmax(12, 16)
        self.coarse = nn.Sequential(
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.SiLU(),
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.SiLU(),
        )
        self.out = nn.Linear(2 * keypoints + 32 * 3 * 4, features)
        # Training only (never at inference): where the instructed object is in this image (in
        # view logit, x, y in -1 .. 1), read from the features. The dataset's privileged label
        # teaches the instruction-modulated keypoints to find *that* object (see locate()).
        self.target_head = _mlp([features, 64, 3])

    def forward(self, images: torch.Tensor, tokens: torch.Tensor) -> torch.Tensor:
        # images: (N, 48, 64, 3) uint8; tokens: (N, MAX_TOKENS), each image's instruction
        x = self.stem(images.permute(0, 3, 1, 2).float() / 255.0 - 0.5)
        film = self.film(mean_of_words(self.film_words(tokens), tokens))
        gamma = film[:, :self.keypoint_count].unsqueeze(2).unsqueeze(3)
        beta = film[:, self.keypoint_count:].unsqueeze(2).unsqueeze(3)
        maps = self.keypoint_maps(x) * (1.0 + gamma) + beta
        return self.out(torch.cat([self.keypoints(maps), self.coarse(x).flatten(1)], dim=1))

    def locate(self, features: torch.Tensor) -> torch.Tensor:
        """(N, features) -> (N, 3): the instructed object's in-view logit and image x, y."""
        return self.target_head(features)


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
        # The data's statistics (set_statistics, before training; saved with the weights): the
        # network sees standardised proprioception and plan start, and predicts each label element
        # in units of its spread, so a 0.3 m lateral endpoint weighs as much as a 1 m forward one.
        self.register_buffer("proprio_mean", torch.zeros(9))
        self.register_buffer("proprio_scale", torch.ones(9))
        self.register_buffer("plan_mean", torch.zeros(PLAN_DIM))
        self.register_buffer("plan_scale", torch.ones(PLAN_DIM))
        self.register_buffer("label_mean", torch.zeros(num_actions, action_dim))
        self.register_buffer("label_scale", torch.ones(num_actions, action_dim))

    def set_statistics(self, proprio: torch.Tensor, plan: torch.Tensor, labels_cartesian: torch.Tensor,
                       floor: float = 0.05) -> None:
        """Means and spreads (std, at least `floor`) of a sample of inputs and Cartesian labels."""
        with torch.no_grad():
            self.proprio_mean.copy_(proprio.mean(0))
            self.proprio_scale.copy_(proprio.std(0).clamp(min=floor))
            self.plan_mean.copy_(plan.mean(0))
            self.plan_scale.copy_(plan.std(0).clamp(min=floor))
            self.label_mean.copy_(labels_cartesian.mean(0))
            self.label_scale.copy_(labels_cartesian.std(0).clamp(min=floor))

    def _sigma_embedding(self, sigma: torch.Tensor) -> torch.Tensor:
        half = 16
        freqs = torch.exp(torch.arange(half, dtype=torch.float32, device=sigma.device) * (-math.log(1000.0) / half))
        angles = sigma.float().unsqueeze(1) * 1000.0 * freqs.unsqueeze(0)
        return self.sigma_in(torch.cat([torch.sin(angles), torch.cos(angles)], dim=1))

    @torch.jit.export
    def encode(self, frames: torch.Tensor, proprio: torch.Tensor, plan: torch.Tensor,
               tokens: torch.Tensor) -> torch.Tensor:
        return self.encode_features(self.encode_frames(frames, tokens), proprio, plan, tokens)

    def encode_frames(self, frames: torch.Tensor, tokens: torch.Tensor) -> torch.Tensor:
        """(B, h, 48, 64, 3) frames, (B, MAX_TOKENS) -> (B, h, frame_features)."""
        b = frames.shape[0]
        return self.frame_encoder(frames.reshape(b * self.history, 48, 64, 3),
                                  tokens.repeat_interleave(self.history, dim=0)).reshape(b, self.history, -1)

    @torch.jit.export
    def encode_features(self, f: torch.Tensor, proprio: torch.Tensor, plan: torch.Tensor,
                        tokens: torch.Tensor) -> torch.Tensor:
        """encode() from the frames' encoder features (B, h, frame_features): training with a
        frozen encoder computes those once per frame (of an episode: they depend on its words)."""
        b = f.shape[0]
        vision = self.vision((f + self.slot.unsqueeze(0)).reshape(b, -1))
        words = mean_of_words(self.words(tokens), tokens)
        proprio = (proprio - self.proprio_mean) / self.proprio_scale
        plan = (plan - self.plan_mean) / self.plan_scale
        return self.fuse(torch.cat([vision, self.proprio(proprio), self.plan(plan), self.language(words)], dim=1))

    @torch.jit.export
    def denoise_standardised(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        """The clean chunk's estimate in Cartesian coordinates (endpoints as local x, y, z, not
        r, theta, psi), each element standardised by the label statistics (what training fits)."""
        b = x.shape[0]
        h = torch.cat([self.action_in(x.reshape(b, -1)), self._sigma_embedding(sigma), context], dim=1)
        return self.action_out(h).reshape(b, self.num_actions, self.action_dim)

    @torch.jit.export
    def denoise_cartesian(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        return self.label_mean + self.label_scale * self.denoise_standardised(context, x, sigma)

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
