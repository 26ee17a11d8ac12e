"""The Python side of the learned-model tests: what the trainer's code computes, written as
text for the C++ test to compare with.

  reference.py dataset FILE.h5          per dataset of each demo: name dtype shape sum first last
  reference.py model POLICY.pt OUT.txt  seeded inputs and the module's velocity and VJP on them,
                                        plus features.py's plan features and tokens
  reference.py export OUT.pt HISTORY    an untrained policy (seeded), exported as aeroact-train does
  reference.py draws FILE.h5 N          the training sampler's share of search labels in N draws
                                        over the search demos taken three times and the others
                                        once, uniform and with task_balance, and the usable counts
"""
import sys

import numpy as np


def dataset(path):
    import h5py
    with h5py.File(path, "r") as f:
        data = f["data"]
        print(f"@data total {int(data.attrs['total'])}")
        for name in sorted(data.keys()):
            g = data[name]
            for key in ("instruction", "task", "target"):
                v = g.attrs[key]
                print(f"@{name} {key} {v.decode() if isinstance(v, bytes) else v}")
            items = [("actions", g["actions"])] + [("obs/" + k, g["obs"][k]) for k in sorted(g["obs"].keys())]
            for key, d in items:
                if d.dtype == object:  # vlen uint8: the JPEG frames
                    rows = d[()]
                    print(f"{name}/{key} vlen_uint8 {len(rows)} {sum(int(r.sum()) for r in rows)} "
                          f"{len(rows[0])} {len(rows[-1])}")
                    continue
                a = d[()]
                flat = a.reshape(-1).astype(np.float64)
                print(f"{name}/{key} {a.dtype} {','.join(map(str, a.shape))} {flat.sum():.17g} {flat[0]:.17g} "
                      f"{flat[-1]:.17g}")


def model(path, out):
    import torch
    from aeroact_learned.features import plan_features, tokenize
    module = torch.jit.load(path)
    h = int(module.history)
    rng = np.random.default_rng(7)
    frames = rng.integers(0, 256, (1, h, 48, 64, 3), dtype=np.uint8)
    proprio = rng.normal(size=(1, 9)).astype(np.float32)
    plan_in = [0.3, rng.normal(size=3), 0.4, rng.normal(size=3), 2.9, rng.normal(size=3), rng.normal(size=3)]
    plan = plan_features(*plan_in)[None, :]
    text = "Keep the ORANGE cube in view, please"
    tokens = np.asarray([tokenize(text, list(module.vocabulary))], dtype=np.int64)
    x = rng.normal(size=(1, 24, 9)).astype(np.float32)
    e = rng.normal(size=(1, 24, 9)).astype(np.float32)
    sigma = 0.5
    ctx = module.encode(torch.from_numpy(frames), torch.from_numpy(proprio), torch.from_numpy(plan),
                        torch.from_numpy(tokens))
    xt = torch.from_numpy(x).requires_grad_(True)
    v = module.velocity(ctx, xt, torch.tensor([sigma]))
    (g,) = torch.autograd.grad(v, xt, torch.from_numpy(e))

    def line(name, a):
        return name + " " + " ".join(f"{float(z):.9g}" for z in np.asarray(a, dtype=np.float64).reshape(-1)) + "\n"

    with open(out, "w") as f:
        f.write(f"history {h}\n")
        f.write(line("frames", frames))
        f.write(line("proprio", proprio))
        f.write(line("plan_in", np.concatenate([[plan_in[0]], plan_in[1], [plan_in[2]], plan_in[3], [plan_in[4]],
                                               plan_in[5], plan_in[6]])))
        f.write(line("plan", plan))
        f.write("text " + text + "\n")
        f.write(line("tokens", tokens))
        f.write(line("x", x))
        f.write(line("e", e))
        f.write(f"sigma {sigma}\n")
        f.write(line("v", v.detach().numpy()))
        f.write(line("vjp", g.numpy()))


def export_fresh(out, history):
    import torch
    from aeroact_learned.export import export
    from aeroact_learned.model import Policy
    torch.manual_seed(5)
    export(Policy(history=history), out)


def draws(path, n):
    from aeroact_learned import data
    episodes, _ = data.load(path)
    episodes = [e for e in episodes for _ in range(3 if e.task == "search" else 1)]
    for name, balance in (("uniform", False), ("balanced", True)):
        sampler = data.Sampler(episodes, 1, 3, seed=4, task_balance=balance)
        tasks = [sampler.episodes[sampler.index[p][0]].task for p in sampler.picks(n)]
        print(f"{name} {sum(t == 'search' for t in tasks) / n:.6f}")
    for task in ("search", "track"):
        print(f"usable_{task} {sum(int(e.usable.sum()) for e in episodes if e.task == task)}")


if __name__ == "__main__":
    if sys.argv[1] == "dataset":
        dataset(sys.argv[2])
    elif sys.argv[1] == "draws":
        draws(sys.argv[2], int(sys.argv[3]))
    elif sys.argv[1] == "export":
        export_fresh(sys.argv[2], int(sys.argv[3]))
    else:
        model(sys.argv[2], sys.argv[3])
