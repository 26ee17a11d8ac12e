"""An example model worker: the exact flow field of a Gaussian mixture over chunks (numpy only).

  two-way - two modes, drift left or right of the current heading at cruise speed (multimodal:
            independent samples pick either; guided ones keep the previous chunk's choice);
  hover   - one mode: hold position (r = 0, zero end velocity and acceleration).

Run:  python3 -m aeroact_worker.example --endpoint tcp://127.0.0.1:5555 [--model two-way] [--delay 0.184]
"""
import argparse
import math
import sys

import numpy as np

from .model import Model
from .server import serve


class MixtureModel(Model):
    """v(x, sigma) = sum_k r_k(x) [mu_k + c_k (x - sigma mu_k)], c_k = (sigma s_k^2 - (1 - sigma)) / S_k,
    S_k = sigma^2 s_k^2 + (1 - sigma)^2 (sigma = 0 noise, 1 data)."""

    supports_vjp = True

    def __init__(self, model_id, means, stds, weights):
        self.model_id = model_id
        self.means = [np.asarray(m, dtype=np.float64).reshape(self.num_actions, self.action_dim) for m in means]
        self.stds = list(stds)
        self.weights = np.asarray(weights, dtype=np.float64) / np.sum(weights)

    def encode(self, obs):
        return None  # the example ignores the observation

    def _parts(self, x, sigma):
        logp, S, c = [], [], []
        for mu, s, w in zip(self.means, self.stds, self.weights):
            Sk = sigma * sigma * s * s + (1 - sigma) ** 2
            S.append(Sk)
            c.append((sigma * s * s - (1 - sigma)) / Sk)
            logp.append(math.log(w) - 0.5 * x.size * math.log(Sk) - np.sum((x - sigma * mu) ** 2) / (2 * Sk))
        logp = np.asarray(logp)
        r = np.exp(logp - logp.max())
        return r / r.sum(), S, c

    def velocity(self, context, x, sigma):
        r, S, c = self._parts(x, sigma)
        return sum(rk * (mu + ck * (x - sigma * mu)) for rk, mu, ck in zip(r, self.means, c))

    def vjp(self, context, x, sigma, e):
        r, S, c = self._parts(x, sigma)
        g = [-(x - sigma * mu) / Sk for mu, Sk in zip(self.means, S)]
        g_mean = sum(rk * gk for rk, gk in zip(r, g))
        out = np.zeros_like(x)
        for rk, mu, ck, gk in zip(r, self.means, c, g):
            vk = mu + ck * (x - sigma * mu)
            out += rk * ck * e + rk * np.sum(vk * e) * (gk - g_mean)
        return out


def drift_chunk(side, speed=1.0, angle=0.35, T=2.0, p=24):
    """Every action: the endpoint speed*T ahead, `angle` to the left (side=+1) or right (-1),
    arriving at cruise velocity: [r, theta, psi, v_end, a_end] in the local frame."""
    psi = side * angle
    v_end = [speed * math.cos(psi), speed * math.sin(psi), 0.0]
    row = [speed * T, 0.0, psi] + v_end + [0.0, 0.0, 0.0]
    return [row] * p


def make(name):
    if name == "two-way":
        return MixtureModel("example-two-way", [drift_chunk(+1), drift_chunk(-1)], [0.02, 0.02], [0.5, 0.5])
    if name == "hover":
        return MixtureModel("example-hover", [[[0.0] * 9] * 24], [0.0], [1.0])
    raise SystemExit(f"unknown model '{name}' (two-way | hover)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--endpoint", default="tcp://127.0.0.1:5555", help="ZeroMQ endpoint to bind")
    ap.add_argument("--model", default="two-way", help="two-way | hover")
    ap.add_argument("--delay", type=float, default=0.0, help="emulated encoder latency per observation, s")
    args = ap.parse_args(argv)
    serve(make(args.model), args.endpoint, delay_s=args.delay)
    return 0


if __name__ == "__main__":
    sys.exit(main())
