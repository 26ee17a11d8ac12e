"""A frozen frame encoder's features of one dataset file's frames, kept on disk (aeroact-train
--feature-cache DIR), so that the runs on one encoder (training seeds, h = 1 and h = 9 heads)
encode each frame once and need not hold the images. A cache file is named by the dataset file's
content and the encoder's weights: another file, a file rewritten or extended, or another encoder
misses; it never gives stale features. A cache file that does not read, or does not fit the
file's episodes, is a miss with its reason (the frames are encoded and the file written anew)."""
import hashlib
import os
import zipfile

import numpy as np


def file_digest(path, block=16 << 20):
    """The dataset file's content (not its name or time): a copy hits, a rewrite misses."""
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as f:
        while chunk := f.read(block):
            h.update(chunk)
    return h.hexdigest()


def encoder_digest(encoder):
    """The frame encoder's weights: names, shapes, dtypes and values."""
    h = hashlib.blake2b(digest_size=16)
    for name, t in sorted(encoder.state_dict().items()):
        h.update(f"{name} {tuple(t.shape)} {t.dtype}\n".encode())
        h.update(t.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def path_of(cache_dir, data_key, encoder_key):
    return os.path.join(cache_dir, f"{data_key}-{encoder_key}.npz")


def load(path, episodes):
    """Sets each episode's features from the cache file at path; "" on a hit, else why not (then
    no episode is changed). Episodes are matched by their demo name in the dataset file."""
    if not os.path.exists(path):
        return "no cache file"
    try:
        with np.load(path, allow_pickle=False) as z:
            found = {}
            for ep in episodes:
                if ep.demo not in z.files:
                    return f"{os.path.basename(path)} has no features for {ep.demo}"
                f = z[ep.demo]
                if f.dtype != np.float32 or f.ndim != 2 or f.shape[0] != len(ep):
                    return (f"{os.path.basename(path)}: {ep.demo}'s features are {f.dtype} {f.shape}, "
                            f"not float32 ({len(ep)}, n)")
                found[ep.demo] = f
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        return f"{os.path.basename(path)} does not read: {e}"
    for ep in episodes:
        ep.features = found[ep.demo]
    return ""


def save(path, episodes):
    """Writes the episodes' features (whole or not at all: a temporary file, then renamed)."""
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "wb") as f:
        np.savez(f, **{ep.demo: np.ascontiguousarray(ep.features, dtype=np.float32) for ep in episodes})
    os.replace(tmp, path)
