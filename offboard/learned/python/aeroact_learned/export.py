"""TorchScript export of a trained policy: a module with encode() and velocity() (what the C++
service calls), its configuration in attributes the service checks."""
from typing import List

import torch

from .features import MAX_TOKENS, VOCABULARY

DOWNSAMPLE = 5  # 320 x 240 camera frames -> the 64 x 48 the encoder takes


class Exported(torch.nn.Module):
    def __init__(self, policy):
        super().__init__()
        self.policy = policy
        self.history = policy.history
        self.stride = policy.stride
        self.num_actions = policy.num_actions
        self.action_dim = policy.action_dim
        self.vocabulary: List[str] = list(VOCABULARY)
        self.max_tokens = MAX_TOKENS
        self.downsample = DOWNSAMPLE
        self.format = 1

    @torch.jit.export
    def encode(self, frames: torch.Tensor, proprio: torch.Tensor, plan: torch.Tensor,
               tokens: torch.Tensor) -> torch.Tensor:
        return self.policy.encode(frames, proprio, plan, tokens)

    @torch.jit.export
    def velocity(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        return self.policy.velocity(context, x, sigma)

    def forward(self, context: torch.Tensor, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        return self.policy.velocity(context, x, sigma)


def export(policy, path):
    policy.eval()
    scripted = torch.jit.script(Exported(policy))
    scripted.save(path)
    return scripted
