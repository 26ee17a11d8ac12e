"""Trains the policy on a dataset from aeroact-dataset (CPU), with a validation split by episode,
progress on stderr, a loss curve (PNG + CSV), the checkpoint and its TorchScript export.

    python3 -m aeroact_learned.train --data build/dataset/demos.h5 --out build/learned/h9 --history 9
"""
import argparse
import csv
import json
import os
import sys
import time

import numpy as np
import torch

from . import data as dataset
from .export import export
from .model import Policy, sample, to_cartesian

SIGMA_GRID = (0.0, 0.25, 0.5, 0.75)  # where the service's 4 Euler steps evaluate the field


def to_tensors(batch):
    return {k: torch.from_numpy(v) for k, v in batch.items()}


def flow_loss(policy, b, generator, aux_weight, sigma=None, noise=None):
    """Flow matching: x_sigma = (1 - sigma) x0 + sigma a. The network predicts the clean chunk
    (velocity (a_hat - x) / (1 - sigma)), trained on |a_hat - a|^2 with the endpoints in Cartesian
    coordinates (model.to_cartesian) (the velocity loss weighted by
    (1 - sigma)^2, well conditioned near sigma = 1); plus the consequence term (future frames'
    features, the targets from the same encoder without gradient)."""
    n = b["actions"].shape[0]
    if sigma is None:
        uniform = torch.rand(n, generator=generator)
        grid = torch.tensor(SIGMA_GRID)[torch.randint(0, len(SIGMA_GRID), (n,), generator=generator)]
        sigma = torch.where(torch.rand(n, generator=generator) < 0.5, grid, uniform)
    if noise is None:
        noise = torch.randn(b["actions"].shape, generator=generator)
    a = b["actions"]
    x = (1 - sigma)[:, None, None] * noise + sigma[:, None, None] * a
    context = policy.encode(b["frames"], b["proprio"], b["plan"], b["tokens"])
    action_loss = ((policy.denoise_cartesian(context, x, sigma) - to_cartesian(a)) ** 2).mean()
    aux = torch.zeros(())
    if aux_weight > 0:
        fut = b["future"]
        with torch.no_grad():
            target = policy.frame_encoder(fut.reshape(-1, 48, 64, 3)).reshape(fut.shape[0], fut.shape[1], -1)
        aux = ((policy.consequences(context, a) - target) ** 2).mean()
    return action_loss, aux


def main(argv=None):
    p = argparse.ArgumentParser(prog="aeroact-train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="exit codes: 0 trained, 2 usage, 3 data error")
    p.add_argument("--data", required=True, help="HDF5 file from aeroact-dataset")
    p.add_argument("--out", required=True, help="folder for policy.pt (TorchScript), checkpoint.pt, loss.png")
    p.add_argument("--history", type=int, default=9, help="reference frames h (1 or 9; default 9)")
    p.add_argument("--stride", type=int, default=3, help="frame stride in actions (default 3)")
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--aux-weight", type=float, default=0.1, help="consequence (future-frame) loss weight; 0 off")
    p.add_argument("--val-fraction", type=float, default=0.1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    p.add_argument("--eval-every", type=int, default=100)
    args = p.parse_args(argv)
    if args.history < 1 or args.steps < 1 or args.batch < 1:
        p.error("--history, --steps and --batch must be positive")

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    try:
        episodes, meta = dataset.load(args.data)
    except (OSError, KeyError) as e:
        print(f"aeroact-train: {args.data}: {e}", file=sys.stderr)
        return 3
    if len(episodes) < 2:
        print(f"aeroact-train: {args.data}: {len(episodes)} episode(s); at least 2 (train and validation)",
              file=sys.stderr)
        return 3
    if meta["collided"]:
        print(f"aeroact-train: {len(meta['collided'])} demos ended in a collision and are left out", file=sys.stderr)
    train_eps, val_eps = dataset.split(episodes, args.val_fraction, args.seed)
    train = dataset.Sampler(train_eps, args.history, args.stride, seed=args.seed)
    val = dataset.Sampler(val_eps, args.history, args.stride, seed=args.seed + 1)
    print(f"aeroact-train: {len(train_eps)} training episodes ({len(train)} samples), {len(val_eps)} validation "
          f"({len(val)}), h = {args.history}, stride {args.stride}", file=sys.stderr)

    policy = Policy(history=args.history, stride=args.stride)
    opt = torch.optim.AdamW(policy.parameters(), lr=args.lr, weight_decay=1e-4)
    warmup = max(1, args.steps // 20)  # linear warm-up, then cosine decay to 5 %
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda i: min(1.0, (i + 1) / warmup) * (
        0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * min(1.0, i / args.steps)))))
    gen = torch.Generator().manual_seed(args.seed)
    # A fixed validation set: the same samples, noise and sigmas every time.
    val_batch = to_tensors(val.batch(256))
    vgen = torch.Generator().manual_seed(args.seed + 7)
    val_sigma = torch.rand(256, generator=vgen)
    val_noise = torch.randn(val_batch["actions"].shape, generator=vgen)

    os.makedirs(args.out, exist_ok=True)
    curve = []
    start = time.time()
    for step in range(1, args.steps + 1):
        policy.train()
        b = to_tensors(train.batch(args.batch))
        action_loss, aux = flow_loss(policy, b, gen, args.aux_weight)
        loss = action_loss + args.aux_weight * aux
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 1.0)
        opt.step()
        sched.step()
        if step % args.eval_every == 0 or step == args.steps or step == 1:
            policy.eval()
            with torch.no_grad():
                vl, _ = flow_loss(policy, val_batch, None, 0.0, val_sigma, val_noise)
                ctx = policy.encode(val_batch["frames"], val_batch["proprio"], val_batch["plan"], val_batch["tokens"])
                chunk = sample(policy, ctx, val_noise)
                rms = float(((chunk - val_batch["actions"]) ** 2).mean().sqrt())
            curve.append((step, float(action_loss), float(aux), float(vl), rms))
            wall = time.time() - start
            print(f"\rstep {step}/{args.steps}  loss {float(action_loss):.4f}  aux {float(aux):.4f}  "
                  f"val {float(vl):.4f}  val sample rms {rms:.3f}  {wall:.0f} s, about "
                  f"{wall / step * (args.steps - step):.0f} s left   ", end="", file=sys.stderr, flush=True)
    print("", file=sys.stderr)

    with open(os.path.join(args.out, "loss.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "train_action_loss", "train_aux_loss", "val_action_loss", "val_sample_rms"])
        w.writerows(curve)
    plot(curve, os.path.join(args.out, "loss.png"), args)
    record = {"command": " ".join(["aeroact-train"] + (argv if argv is not None else sys.argv[1:])),
              "data": os.path.abspath(args.data), "data_env_args": str(meta.get("env_args", "")),
              "left_out_collided": list(meta["collided"]),
              "episodes": {"train": [e.name for e in train_eps], "val": [e.name for e in val_eps]},
              "config": policy.config(), "seed": args.seed, "steps": args.steps, "batch": args.batch,
              "aux_weight": args.aux_weight, "final": dict(zip(["step", "train_action_loss", "train_aux_loss",
                                                                "val_action_loss", "val_sample_rms"], curve[-1])),
              "wall_s": time.time() - start}
    torch.save({"state_dict": policy.state_dict(), "config": policy.config(), "record": record},
               os.path.join(args.out, "checkpoint.pt"))
    export(policy, os.path.join(args.out, "policy.pt"))
    with open(os.path.join(args.out, "train.json"), "w") as f:
        json.dump(record, f, indent=2)
    print(f"aeroact-train: wrote {args.out}/policy.pt (val action loss {curve[-1][3]:.4f}, "
          f"sample rms {curve[-1][4]:.3f})", file=sys.stderr)
    return 0


def plot(curve, path, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    c = np.array(curve)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(c[:, 0], c[:, 1], label="train flow loss")
    ax.plot(c[:, 0], c[:, 3], label="validation flow loss")
    ax.plot(c[:, 0], c[:, 4], label="validation 4-step sample RMS")
    if args.aux_weight > 0:
        ax.plot(c[:, 0], c[:, 2], label="train consequence loss")
    ax.set_xlabel("step")
    ax.set_yscale("log")
    ax.set_title(f"aeroact-train, h = {args.history}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)


if __name__ == "__main__":
    sys.exit(main())
