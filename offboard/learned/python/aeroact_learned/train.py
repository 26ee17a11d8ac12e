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
from . import feature_cache
from .export import export
from .model import Policy, sample, to_cartesian

SIGMA_GRID = (0.0, 0.25, 0.5, 0.75)  # where the service's 4 Euler steps evaluate the field
# One row of the training curve (loss.csv, train.json's "final", loss.png).
CURVE_COLUMNS = ("step", "train_action_loss", "train_aux_loss", "val_action_loss", "val_sample_rms",
                 "val_first_endpoint_rms_x", "val_first_endpoint_rms_y", "val_first_endpoint_mean_rms_y",
                 "train_probe_loss", "train_target_loss", "val_target_loss", "val_target_in_view_accuracy",
                 "val_target_image_rms")


def to_tensors(batch):
    return {k: torch.from_numpy(v) for k, v in batch.items()}


def flow_loss(policy, b, generator, aux_weight, sigma=None, noise=None, target_weight=0.0):
    """Flow matching: x_sigma = (1 - sigma) x0 + sigma a. The network predicts the clean chunk
    (velocity (a_hat - x) / (1 - sigma)), trained on |a_hat - a|^2 (the velocity loss weighted by
    (1 - sigma)^2, well conditioned near sigma = 1) with the endpoints in Cartesian coordinates
    (model.to_cartesian) and every element standardised by the label statistics; plus the
    consequence term (future frames' features, the targets from the same encoder without gradient)
    and the target term (target_loss on the newest frame's features; not for a frozen encoder).
    Returns (action loss, consequence loss, target loss)."""
    n = b["actions"].shape[0]
    if sigma is None:
        uniform = torch.rand(n, generator=generator)
        grid = torch.tensor(SIGMA_GRID)[torch.randint(0, len(SIGMA_GRID), (n,), generator=generator)]
        sigma = torch.where(torch.rand(n, generator=generator) < 0.5, grid, uniform)
    if noise is None:
        noise = torch.randn(b["actions"].shape, generator=generator)
    a = b["actions"]
    x = (1 - sigma)[:, None, None] * noise + sigma[:, None, None] * a
    f = b["features"] if "features" in b else policy.encode_frames(b["frames"], b["tokens"])
    context = policy.encode_features(f, b["proprio"], b["plan"], b["tokens"])
    target_term = torch.zeros(())
    if target_weight > 0 and "features" not in b and "target_image" in b:
        target_term = target_loss(policy.frame_encoder.locate(f[:, -1]), b["target_image"])
    target = (to_cartesian(a) - policy.label_mean) / policy.label_scale
    action_loss = ((policy.denoise_standardised(context, x, sigma) - target) ** 2).mean()
    aux = torch.zeros(())
    if aux_weight > 0:
        fut = b["future"]
        if "features" in b:
            target = fut
        else:
            with torch.no_grad():
                words = b["tokens"].repeat_interleave(fut.shape[1], dim=0)
                target = policy.frame_encoder(fut.reshape(-1, 48, 64, 3), words).reshape(fut.shape[0], fut.shape[1], -1)
        aux = ((policy.consequences(context, a) - target) ** 2).mean()
    return action_loss, aux, target_term


def target_loss(predicted, label):
    """Where the instructed object is in the image: logistic loss on in view, squared error of
    its image position over the frames that show it. label (N, 3): in view 0 / 1, x, y."""
    seen = label[:, 0]
    in_view = torch.nn.functional.binary_cross_entropy_with_logits(predicted[:, 0], seen)
    position = (((predicted[:, 1:] - label[:, 1:]) ** 2).sum(1) * seen).sum() / seen.sum().clamp(min=1.0)
    return in_view + position


def target_scores(predicted, label):
    """In-view accuracy and the image position's RMS error (frames that show it)."""
    seen = label[:, 0] > 0.5
    accuracy = float(((predicted[:, 0] > 0) == seen).float().mean())
    rms = float((((predicted[seen, 1:] - label[seen, 1:]) ** 2).sum(1).mean()).sqrt()) if seen.any() else float("nan")
    return accuracy, rms


def load_all(paths, images=True):
    """The episodes of every file (named FILE/demo_k when there are several), the collided ones
    (left out), each file's generator settings and (path, its episodes) of each file."""
    episodes, collided, env_args, files = [], [], [], []
    for path in paths:
        try:
            eps, meta = dataset.load(path, images=images)
        except (OSError, KeyError) as e:
            raise OSError(f"{path}: {e}") from e
        files.append((path, eps))
        prefix = os.path.basename(path) + "/" if len(paths) > 1 else ""
        for ep in eps:
            ep.name = prefix + ep.name
        episodes += eps
        collided += [prefix + k for k in meta["collided"]]
        args = meta.get("env_args", "")
        env_args.append(args.decode() if isinstance(args, bytes) else str(args))
    return episodes, {"collided": collided, "env_args": env_args, "files": files}


def encode(policy, b):
    if "features" in b:
        return policy.encode_features(b["features"], b["proprio"], b["plan"], b["tokens"])
    return policy.encode(b["frames"], b["proprio"], b["plan"], b["tokens"])


def features_from_cache(policy, files, cache_dir):
    """Each file's episodes' features from the cache, or encoded (their frames read, then
    dropped) and written to it; progress on stderr."""
    encoder_key = feature_cache.encoder_digest(policy.frame_encoder)
    for path, eps in files:
        t0 = time.time()
        cached = feature_cache.path_of(cache_dir, feature_cache.file_digest(path), encoder_key)
        why = feature_cache.load(cached, eps)
        if not why:
            print(f"aeroact-train: {path}: features from {cached} ({time.time() - t0:.0f} s)", file=sys.stderr)
            continue
        print(f"aeroact-train: {path}: encoding its frames ({why})", file=sys.stderr)
        dataset.load_images(path, eps)
        encode_episodes(policy, eps)
        feature_cache.save(cached, eps)
        for ep in eps:
            ep.images = None
        print(f"aeroact-train: {path}: wrote {cached} ({time.time() - t0:.0f} s)", file=sys.stderr)


def encode_episodes(policy, episodes, chunk=1024):
    """Each frame's encoder features, once (a frozen encoder's output never changes)."""
    policy.eval()
    with torch.no_grad():
        for ep in episodes:
            tokens = torch.from_numpy(ep.tokens).unsqueeze(0)
            ep.features = torch.cat([policy.frame_encoder(torch.from_numpy(ep.images[i:i + chunk]),
                                                          tokens.expand(min(chunk, len(ep) - i), -1))
                                     for i in range(0, len(ep), chunk)]).numpy()


def main(argv=None):
    p = argparse.ArgumentParser(prog="aeroact-train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="exit codes: 0 trained, 2 usage, 3 data error")
    p.add_argument("--data", required=True, nargs="+", metavar="FILE",
                   help="HDF5 file(s) from aeroact-dataset (several: their episodes together)")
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
    p.add_argument("--target-weight", type=float, default=1.0,
                   help="weight of the target term: the frame encoder learns where the instructed object is "
                        "in the image from the dataset's privileged obs/target_image (default 1; 0 off)")
    p.add_argument("--turn-weight", type=float, default=0.0,
                   help="draw training labels with weight 1 + W |first endpoint's lateral| / 0.3 m (default 0: uniform)")
    p.add_argument("--task-balance", action="store_true",
                   help="draw as many labels of each task (search, track) whatever the files hold "
                        "(default: every usable label equally often)")
    p.add_argument("--encoder-from", metavar="CHECKPOINT",
                   help="start the frame encoder from another run's checkpoint.pt (e.g. h = 1's)")
    p.add_argument("--freeze-encoder", action="store_true",
                   help="keep the frame encoder as --encoder-from gave it; each frame is encoded once, "
                        "so h = 9 trains at about h = 1's speed")
    p.add_argument("--feature-cache", metavar="DIR",
                   help="with --freeze-encoder: keep each data file's frame features in DIR, named by the "
                        "file's content and the encoder's weights, and take them from there on the next run "
                        "(no encoding, no images in memory)")
    args = p.parse_args(argv)
    if args.history < 1 or args.steps < 1 or args.batch < 1:
        p.error("--history, --steps and --batch must be positive")
    if args.freeze_encoder and not args.encoder_from:
        p.error("--freeze-encoder needs --encoder-from (a frozen random encoder learns nothing)")
    if args.feature_cache and not args.freeze_encoder:
        p.error("--feature-cache needs --freeze-encoder (a trained encoder's features change every step)")

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    try:
        episodes, meta = load_all(args.data, images=not args.feature_cache)
    except OSError as e:
        print(f"aeroact-train: {e}", file=sys.stderr)
        return 3
    if len(episodes) < 2:
        print(f"aeroact-train: {' '.join(args.data)}: {len(episodes)} episode(s); at least 2 (train and validation)",
              file=sys.stderr)
        return 3
    if meta["collided"]:
        print(f"aeroact-train: {len(meta['collided'])} demos ended in a collision and are left out", file=sys.stderr)
    train_eps, val_eps = dataset.split(episodes, args.val_fraction, args.seed)
    train = dataset.Sampler(train_eps, args.history, args.stride, seed=args.seed, features=args.freeze_encoder,
                            turn_weight=args.turn_weight, task_balance=args.task_balance)
    val = dataset.Sampler(val_eps, args.history, args.stride, seed=args.seed + 1, features=args.freeze_encoder)
    target_weight = args.target_weight
    if target_weight > 0 and args.freeze_encoder:
        target_weight = 0.0  # the frozen encoder learnt it already
    elif target_weight > 0 and not (train.has_target_image and val.has_target_image):
        print("aeroact-train: the data has no obs/target_image (written before it was recorded): "
              "training without the target term", file=sys.stderr)
        target_weight = 0.0
    print(f"aeroact-train: {len(train_eps)} training episodes ({len(train)} samples), {len(val_eps)} validation "
          f"({len(val)}), h = {args.history}, stride {args.stride}", file=sys.stderr)

    policy = Policy(history=args.history, stride=args.stride)
    if args.encoder_from:
        try:
            source = torch.load(args.encoder_from, map_location="cpu")["state_dict"]
            policy.frame_encoder.load_state_dict({k[len("frame_encoder."):]: v for k, v in source.items()
                                                  if k.startswith("frame_encoder.")})
        except (OSError, KeyError, RuntimeError) as e:
            print(f"aeroact-train: --encoder-from {args.encoder_from}: {e}", file=sys.stderr)
            return 3
    if args.freeze_encoder:
        policy.frame_encoder.requires_grad_(False)
        if args.feature_cache:
            try:
                features_from_cache(policy, meta["files"], args.feature_cache)
            except OSError as e:
                print(f"aeroact-train: --feature-cache {args.feature_cache}: {e}", file=sys.stderr)
                return 3
        else:
            print("aeroact-train: encoding every frame once (frozen encoder)", file=sys.stderr)
            encode_episodes(policy, train_eps + val_eps)
    stats = to_tensors(train.batch(min(4096, 4 * len(train)), with_frames=False))
    policy.set_statistics(stats["proprio"], stats["plan"], to_cartesian(stats["actions"]).reshape(-1, 24, 9))
    del stats
    opt = torch.optim.AdamW([q for q in policy.parameters() if q.requires_grad], lr=args.lr, weight_decay=1e-4)
    warmup = max(1, args.steps // 20)  # linear warm-up, then cosine decay to 5 %
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda i: min(1.0, (i + 1) / warmup) * (
        0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * min(1.0, i / args.steps)))))
    gen = torch.Generator().manual_seed(args.seed)
    # A fixed validation set: the same samples, noise and sigmas every time.
    val_batch = to_tensors(val.batch(256))
    vgen = torch.Generator().manual_seed(args.seed + 7)
    val_sigma = torch.rand(256, generator=vgen)
    val_noise = torch.randn(val_batch["actions"].shape, generator=vgen)
    # The same on training samples: a smooth training curve (each step's batch loss is noisy).
    probe_batch = to_tensors(train.batch(256))
    probe_sigma = torch.rand(256, generator=vgen)
    probe_noise = torch.randn(probe_batch["actions"].shape, generator=vgen)

    os.makedirs(args.out, exist_ok=True)
    curve = []
    start = time.time()
    for step in range(1, args.steps + 1):
        policy.train()
        b = to_tensors(train.batch(args.batch))
        action_loss, aux, target_term = flow_loss(policy, b, gen, args.aux_weight, target_weight=target_weight)
        loss = action_loss + args.aux_weight * aux + target_weight * target_term
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 1.0)
        opt.step()
        sched.step()
        if step % args.eval_every == 0 or step == args.steps or step == 1:
            policy.eval()
            with torch.no_grad():
                vl, _, vt = flow_loss(policy, val_batch, None, 0.0, val_sigma, val_noise, target_weight)
                probe, _, _ = flow_loss(policy, probe_batch, None, 0.0, probe_sigma, probe_noise)
                t_acc, t_rms = float("nan"), float("nan")
                if target_weight > 0:
                    t_acc, t_rms = target_scores(
                        policy.frame_encoder.locate(policy.encode_frames(val_batch["frames"], val_batch["tokens"])[:, -1]),
                        val_batch["target_image"])
                ctx = encode(policy, val_batch)
                chunk = sample(policy, ctx, val_noise)
                rms = float(((chunk - val_batch["actions"]) ** 2).mean().sqrt())
                # The first action's endpoint (local x forward, y lateral): whether it steers.
                err = to_cartesian(chunk)[:, 0, :2] - to_cartesian(val_batch["actions"])[:, 0, :2]
                rms_x, rms_y = (float(v) for v in (err ** 2).mean(0).sqrt())
                # At sigma = 0 the input is pure noise: the estimate is E[a | observation], the
                # predictable part (a sample also carries the label's own spread).
                mean = policy.denoise_cartesian(ctx, val_noise, torch.zeros(256))[:, 0, 1]
                mean_y = float(((mean - to_cartesian(val_batch["actions"])[:, 0, 1]) ** 2).mean().sqrt())
            curve.append((step, float(action_loss), float(aux), float(vl), rms, rms_x, rms_y, mean_y, float(probe),
                          float(target_term), float(vt), t_acc, t_rms))
            wall = time.time() - start
            print(f"\rstep {step}/{args.steps}  loss {float(action_loss):.4f}  aux {float(aux):.4f}  "
                  f"val {float(vl):.4f}  val sample rms {rms:.3f} (first endpoint x {rms_x:.3f} y {rms_y:.3f} m, mean y {mean_y:.3f})  "
                  f"target in view {t_acc:.2f} image rms {t_rms:.3f}  {wall:.0f} s, about "
                  f"{wall / step * (args.steps - step):.0f} s left   ", end="", file=sys.stderr, flush=True)
    print("", file=sys.stderr)

    with open(os.path.join(args.out, "loss.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(CURVE_COLUMNS)
        w.writerows(curve)
    plot(curve, os.path.join(args.out, "loss.png"), args)
    record = {"command": " ".join(["aeroact-train"] + (argv if argv is not None else sys.argv[1:])),
              "data": [os.path.abspath(d) for d in args.data], "data_env_args": meta["env_args"],
              "left_out_collided": list(meta["collided"]),
              "episodes": {"train": [e.name for e in train_eps], "val": [e.name for e in val_eps]},
              "config": policy.config(), "seed": args.seed, "steps": args.steps, "batch": args.batch,
              "aux_weight": args.aux_weight, "target_weight": target_weight,
              "final": dict(zip(CURVE_COLUMNS, curve[-1])),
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
    col = {name: i for i, name in enumerate(CURVE_COLUMNS)}
    fig, ax = plt.subplots(figsize=(7, 4))
    step = c[:, col["step"]]
    ax.plot(step, c[:, col["train_probe_loss"]], label="train flow loss (fixed samples)")
    ax.plot(step, c[:, col["val_action_loss"]], label="validation flow loss")
    ax.plot(step, c[:, col["val_sample_rms"]], label="validation 4-step sample RMS")
    if args.aux_weight > 0:
        ax.plot(step, c[:, col["train_aux_loss"]], label="train consequence loss")
    if not np.isnan(c[:, col["val_target_image_rms"]]).all():
        ax.plot(step, c[:, col["val_target_loss"]], label="validation target loss")
    ax.set_xlabel("step")
    ax.set_yscale("log")
    ax.set_title(f"aeroact-train, h = {args.history}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)


if __name__ == "__main__":
    sys.exit(main())
