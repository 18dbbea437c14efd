"""The batch command line (argparse) -> :class:`BatchOptions` (bpy-free)."""

import argparse
import dataclasses
from typing import List, Optional, Sequence, Tuple

from .. import thumbnail
from ..core.pipeline import RESOLUTION_MAX, RESOLUTION_MIN
from .inputs import ALL_EXTENSIONS
from .shards import parse_shard, shard_report_name

# Formats the batch command can write: seg (parts.seg), json (skeleton.json, shape.json,
# thumb_<B>.json), skt (thumb_<B>.skt, the compact binary descriptor), glb, obj, png.
KNOWN_FORMATS = ("seg", "json", "skt", "glb", "obj", "png")
DEFAULT_FORMATS = ("json", "glb", "png", "seg")
# Thumbnail budgets and Eq. 3.5 weights.
DEFAULT_BUDGETS = thumbnail.DEFAULT_BUDGETS
DEFAULT_WEIGHTS = thumbnail.DEFAULT_WEIGHTS


@dataclasses.dataclass
class BatchOptions:
    inputs: List[str]
    output: str
    resolution: int = 80
    formats: Sequence[str] = DEFAULT_FORMATS
    render_size: int = 512
    jobs: int = 1
    timeout_per_model: Optional[float] = None
    force: bool = False
    up_axis: str = "auto"  # PNG display only: which input axis points up ("auto": by file type)
    budgets: Sequence[int] = DEFAULT_BUDGETS
    weights: Sequence[float] = DEFAULT_WEIGHTS
    # Internal: run exactly one model (the parent's isolation), write its record here.
    worker_record: Optional[str] = None
    worker_name: Optional[str] = None
    # Scale-out (README "Scale-out"): shard (i, N) of the inputs; a Dask scheduler address and
    # the models per task; models a long-lived worker takes before it is replaced (0: no limit,
    # 1: one process per model). worker_serve: internal, a long-lived worker (batch.pool).
    shard: Optional[Tuple[int, int]] = None
    scheduler: Optional[str] = None
    chunk_size: int = 4
    models_per_worker: int = 0
    worker_serve: bool = False

    def pipeline_options(self):
        """Options that change the results; a model is up to date only if these match."""
        opts = {"resolution": self.resolution}
        if tuple(self.budgets) != DEFAULT_BUDGETS or tuple(self.weights) != DEFAULT_WEIGHTS:
            opts.update(budgets=list(self.budgets), weights=list(self.weights))  # thumbnails
        return opts

    def isolated(self):
        return (self.worker_record is None and not self.worker_serve
                and (self.jobs > 1 or self.timeout_per_model is not None))

    def report_name(self):
        """report.json, or report.shard-<i>-of-<N>.json for a shard (merged by merge-reports)."""
        return "report.json" if self.shard is None else shard_report_name(self.shard)


def _formats(text):
    items = [s.strip().lower() for s in text.split(",") if s.strip()]
    if not items:
        raise argparse.ArgumentTypeError("empty format list")
    unknown = [s for s in items if s not in KNOWN_FORMATS]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown format(s) {', '.join(unknown)}; choose from {','.join(KNOWN_FORMATS)}")
    return tuple(dict.fromkeys(items))  # stable, no duplicates


def _number(text, convert, not_a_number, in_range, out_of_range):
    """argparse type: convert(text), checked by in_range(value); the messages get text / value."""
    try:
        value = convert(text)
    except ValueError:
        raise argparse.ArgumentTypeError(not_a_number.format(text=text))
    if not in_range(value):
        raise argparse.ArgumentTypeError(out_of_range.format(text=text, value=value))
    return value


def _resolution(text):
    return _number(text, int, "resolution must be an integer, got {text!r}",
                   lambda v: RESOLUTION_MIN <= v <= RESOLUTION_MAX,
                   f"resolution must be in {RESOLUTION_MIN}..{RESOLUTION_MAX} cells along the longest side, "
                   "got {value}")


def _positive_int(text):
    return _number(text, int, "expected a positive integer, got {text!r}", lambda v: v >= 1,
                   "expected a positive integer, got {value}")


def _positive_float(text):
    return _number(text, float, "expected a number of seconds, got {text!r}", lambda v: v > 0,
                   "expected a positive number of seconds, got {text!r}")


def _shard(text):
    try:
        return parse_shard(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e))


def _non_negative_int(text):
    return _number(text, int, "expected an integer >= 0, got {text!r}", lambda v: v >= 0,
                   "expected an integer >= 0, got {value}")


def _budgets(text):
    try:
        return thumbnail.parse_budgets(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e))


def _weights(text):
    try:
        return thumbnail.parse_weights(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e))


def build_parser(prog="batch_thumbnails.py", default_formats=DEFAULT_FORMATS):
    ap = argparse.ArgumentParser(
        prog=prog,
        description="Decompose meshes into parts and fit thumbnail proxies: per model parts.seg, skeleton.json, "
                    "parts.png, shape.json, thumb_<B>.json/.glb/.obj/.png; and DIR/report.json. Exit status 1 if "
                    "any model failed.")
    ap.add_argument("--input", nargs="+", action="extend", required=True, metavar="PATH",
                    help="mesh files or folders (searched recursively for " + " ".join(ALL_EXTENSIONS) + ")")
    ap.add_argument("--output", required=True, metavar="DIR", help="output folder (created)")
    ap.add_argument("--resolution", type=_resolution, default=80,
                    help=f"voxels along the longest side ({RESOLUTION_MIN}-{RESOLUTION_MAX}, default 80)")
    ap.add_argument("--formats", type=_formats, default=tuple(default_formats),
                    help="comma-separated outputs: " + ",".join(KNOWN_FORMATS) + " (default: "
                         + ",".join(default_formats) + ")")
    ap.add_argument("--budgets", type=_budgets, default=DEFAULT_BUDGETS,
                    help="thumbnail budgets, d-cylinders per model (default 7,20,50)")
    ap.add_argument("--weights", type=_weights, default=DEFAULT_WEIGHTS, metavar="W1,W2,W3",
                    help="distortion weights of Eq. 3.5 (surface, location, volume; default 1/3 each)")
    ap.add_argument("--render-size", type=_positive_int, default=512, help="PNG width and height in pixels")
    ap.add_argument("--up-axis", choices=("auto", "x", "y", "z"), default="auto",
                    help="PNG stills: the input axis shown up (auto: y for OBJ, as stored otherwise)")
    ap.add_argument("--jobs", type=_positive_int, default=1,
                    help="models processed in parallel, each in its own worker process")
    ap.add_argument("--timeout-per-model", type=_positive_float, default=None, metavar="SECONDS",
                    help="run each model in a worker process and give up on it after this long")
    ap.add_argument("--force", action="store_true", help="recompute models whose outputs are up to date")
    ap.add_argument("--shard", type=_shard, default=None, metavar="i/N",
                    help="process only shard i (0-based) of N: a slice fixed by a hash of each file's path "
                         "relative to the inputs' common folder; writes DIR/report.shard-i-of-N.json "
                         "(merge them: python3 -m skelform.batch merge-reports --output DIR)")
    ap.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                    help="run the models on an existing Dask cluster (outputs in the shared DIR)")
    ap.add_argument("--chunk-size", type=_positive_int, default=4, metavar="K",
                    help="with --scheduler: models per cluster task (default 4)")
    ap.add_argument("--models-per-worker", type=_non_negative_int, default=0, metavar="K",
                    help="with --jobs/--timeout-per-model: models a worker process handles before it is "
                         "replaced (default 0: no limit; 1: a new process per model)")
    ap.add_argument("--worker-serve", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--worker-record", help=argparse.SUPPRESS)
    ap.add_argument("--worker-name", help=argparse.SUPPRESS)
    return ap


def parse_args(argv, prog="batch_thumbnails.py", default_formats=DEFAULT_FORMATS):
    ns = build_parser(prog, default_formats).parse_args(argv)
    return BatchOptions(inputs=list(ns.input), output=ns.output, resolution=ns.resolution, formats=ns.formats,
                        render_size=ns.render_size, jobs=ns.jobs, timeout_per_model=ns.timeout_per_model,
                        force=ns.force, up_axis=ns.up_axis, budgets=ns.budgets, weights=ns.weights,
                        worker_record=ns.worker_record, worker_name=ns.worker_name, shard=ns.shard,
                        scheduler=ns.scheduler, chunk_size=ns.chunk_size, models_per_worker=ns.models_per_worker,
                        worker_serve=ns.worker_serve)
