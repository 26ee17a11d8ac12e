"""The learned policy served by the Python model worker (the alternative to the C++ service's
in-process libtorch model): the same TorchScript export, the same inputs (features.py), the VJP
from autograd, batches in one forward pass.

    PYTHONPATH=build/python python3 -m aeroact_learned.worker_model --checkpoint policy.pt \\
        --endpoint tcp://127.0.0.1:5555
then aeroact-inference --worker tcp://127.0.0.1:5555.

Frames arrive as JPEG and are decoded here with Pillow (libjpeg-turbo, as OpenCV in the C++
service; the two decoders may differ by a grey level here and there).
"""
import argparse
import io
import math
import sys

import numpy as np
import torch
from PIL import Image

from aeroact_worker.model import Model
from aeroact_worker.server import serve

from .features import plan_features, tokenize


def area_downsample(rgb, factor):
    h, w, _ = rgb.shape
    blocks = rgb.reshape(h // factor, factor, w // factor, factor, 3).astype(np.int32).sum(axis=(1, 3))
    n = factor * factor
    return ((blocks + n // 2) // n).astype(np.uint8)  # rounded as observation::area_downsample


def heading(q):
    w, x, y, z = q
    # body x axis in the world: first column of R(q)
    return math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))


class LearnedWorkerModel(Model):
    supports_vjp = True

    def __init__(self, checkpoint, threads=1):
        torch.set_num_threads(threads)
        self.module = torch.jit.load(checkpoint)
        self.module.eval()
        self.history = int(self.module.history)
        self.downsample = int(self.module.downsample)
        self.vocabulary = list(self.module.vocabulary)
        self.model_id = f"learned:{checkpoint} (h={self.history}) @python-worker"

    def inputs(self, obs):
        if len(obs.frames) < self.history:
            raise ValueError(f"the observation has {len(obs.frames)} frames; the model needs {self.history}")
        frames = []
        for f in obs.frames[-self.history:]:
            rgb = np.asarray(Image.open(io.BytesIO(f.jpeg)).convert("RGB"))
            frames.append(area_downsample(rgb, self.downsample))
        yaw = heading(obs.orientation)
        if obs.plan is not None:
            plan = plan_features((obs.plan.t_exec_ns - obs.t_obs_ns) * 1e-9, obs.position, yaw, obs.plan.position,
                                 obs.plan.yaw, obs.plan.velocity, obs.plan.acceleration)
        else:
            plan = plan_features(0.0, obs.position, yaw, obs.position, yaw, obs.velocity, obs.acceleration)
        return (np.stack(frames), np.asarray(obs.proprioception, dtype=np.float32), plan,
                np.asarray(tokenize(obs.instruction, self.vocabulary), dtype=np.int64))

    def encode_batch(self, observations):
        parts = [self.inputs(o) for o in observations]
        with torch.no_grad():
            ctx = self.module.encode(*[torch.from_numpy(np.stack([p[i] for p in parts])) for i in range(4)])
        return [ctx[i:i + 1] for i in range(ctx.shape[0])]

    def encode(self, obs):
        return self.encode_batch([obs])[0]

    def velocity_batch(self, contexts, xs, sigma):
        x = torch.from_numpy(np.stack(xs).astype(np.float32))
        with torch.no_grad():
            v = self.module.velocity(torch.cat(contexts), x, torch.full((x.shape[0],), float(sigma)))
        return [a.astype(np.float64) for a in v.numpy()]

    def velocity(self, context, x, sigma):
        return self.velocity_batch([context], [x], sigma)[0]

    def vjp_batch(self, contexts, xs, sigma, cotangents):
        x = torch.from_numpy(np.stack(xs).astype(np.float32)).requires_grad_(True)
        v = self.module.velocity(torch.cat(contexts), x, torch.full((x.shape[0],), float(sigma)))
        (g,) = torch.autograd.grad(v, x, torch.from_numpy(np.stack(cotangents).astype(np.float32)))
        return [a.astype(np.float64) for a in g.numpy()]

    def vjp(self, context, x, sigma, cotangent):
        return self.vjp_batch([context], [x], sigma, [cotangent])[0]


def main(argv=None):
    p = argparse.ArgumentParser(prog="aeroact_learned.worker_model", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="policy.pt from aeroact-train")
    p.add_argument("--endpoint", default="tcp://127.0.0.1:5555")
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args(argv)
    try:
        model = LearnedWorkerModel(args.checkpoint, args.threads)
    except (RuntimeError, ValueError, OSError) as e:
        print(f"aeroact_learned.worker_model: {args.checkpoint}: {e}", file=sys.stderr)
        return 3
    return serve(model, args.endpoint)


if __name__ == "__main__":
    sys.exit(main())
