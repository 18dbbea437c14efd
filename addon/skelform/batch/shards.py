"""``--shard i/N``: a deterministic slice of the inputs, for Slurm array jobs, CI matrices or
plain shells (bpy-free; README "Scale-out").

Every input file gets a key: its path relative to the common folder of all the inputs of the
run, with "/" separators (so the same library mounted at another path on another machine gives
the same keys). A file belongs to shard ``int(sha256(key)[:16], 16) % N``. The slice therefore
depends only on the set of input files, never on the order the paths were given in, and a file
keeps its shard when the library grows (a sorted-order-modulo-N rule would move most files to
another shard whenever one is added, and a re-run would redo them). Hashing balances shards
only statistically: N shards of M files differ by about sqrt(M/N) files.

Model names are assigned over the whole input list sorted by key before it is sliced, so a
model has the same name (and output folder DIR/<name>/) in every shard, whatever the order
of the paths; every shard writes its own DIR/report.shard-<i>-of-<N>.json, and
``python3 -m skelform.batch merge-reports --output DIR`` builds DIR/report.json from them.
"""

import hashlib
import os
import re

from .inputs import assign_names

SHARD_REPORT_PATTERN = re.compile(r"^report\.shard-(\d+)-of-(\d+)\.json$")


def parse_shard(text):
    """"i/N" -> (i, N) with 0 <= i < N; ValueError otherwise."""
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", text or "")
    if not m:
        raise ValueError(f"--shard takes i/N (0 <= i < N), got {text!r}")
    i, n = int(m.group(1)), int(m.group(2))
    if n < 1 or not 0 <= i < n:
        raise ValueError(f"--shard takes i/N with 0 <= i < N, got {text!r}")
    return i, n


def shard_report_name(shard):
    i, n = shard
    return f"report.shard-{i}-of-{n}.json"


def shard_keys(paths):
    """Absolute paths -> their keys (relative to the common folder, "/"-separated)."""
    paths = [os.path.normpath(os.path.abspath(p)) for p in paths]
    if not paths:
        return []
    root = os.path.commonpath(paths)
    if len(paths) == 1 or root in paths:  # one file (or a file that is the common root)
        root = os.path.dirname(root)
    return [os.path.relpath(p, root).replace(os.sep, "/") for p in paths]


def shard_of(key, n):
    return int(hashlib.sha256(key.encode("utf-8")).hexdigest()[:16], 16) % n


def shard_models(models, shard):
    """Sort every discovered model by key, name them over the whole list, keep shard i of N."""
    i, n = shard
    keys = shard_keys([m.path for m in models])
    ordered = sorted(zip(keys, [m.path for m in models]))
    named = assign_names([p for _, p in ordered])
    return [m for (key, _), m in zip(ordered, named) if shard_of(key, n) == i]
