#!/usr/bin/python3
"""Per-stage timings and peak memory of the decomposition engine.

Runs with Debian's /usr/bin/python3 (the interpreter Blender 3.4 uses and the native module is
built for), after scripts/setup.sh. For every model and resolution a fresh child process
decomposes the mesh `--repeat` times and reports the per-stage medians and its peak resident
memory; scikit-image's skeletonize_3d (Lee et al. 1994, Debian python3-skimage) is timed on
the very same occupancy grids as Skelform's thinning in the same child.

    /usr/bin/python3 scripts/bench.py                       # all PSB models, 80/128/256
    /usr/bin/python3 scripts/bench.py --resolutions 80 --models ../shared/data/psb/Human/1.off

Columns: `pipeline` is one decompose() call with the default options, which decomposes in every
ordering of the shape's axes (the "orient" stage, frame_votes, at most at vote_resolution, two
at once) before the final run; `frame` is that final run alone (the sum of the stages but
orient: validate .. label), the pipeline for one frame. At or below vote_resolution the
winner's own run is the result: its stages (timed inside orient, next to another vote) are
the frame, and orient holds what the vote cost beyond them. The ratios divide by skimage's
skeletonize_3d on the same grid: frame/sk and pipe/sk (lower is better), and sk/thin, how
much faster Skelform's thinning alone is.

Prints a table and writes --json (default out/bench.json).
"""
import argparse
import glob
import json
import os
import resource
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))
DEFAULT_DATA = os.path.join(os.environ.get("SKELFORM_SHARED_DATA") or os.path.join(ROOT, "..", "shared", "data"), "psb")


FRAME_EXCLUDES = ("orient",)


def option_value(text):
    """A --option value: true/false, an integer or a number (as DecomposeOptions takes it)."""
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        return int(text)
    except ValueError:
        return float(text)


def frame_ms(stages):
    """The final frame's pipeline: every stage but the orientation vote."""
    return sum(v for k, v in stages.items() if k not in FRAME_EXCLUDES)


def child(path, resolution, repeat, skimage_repeat, frame_votes=None, options=()):
    """Measure one model at one resolution; print one JSON line."""
    import numpy as np
    from skelform import _native

    verts, offsets, indices = _native.read_mesh(path)
    tris, _ = _native.triangulate(offsets, indices)
    opts = _native.DecomposeOptions()
    opts.voxelize.resolution = resolution
    if frame_votes is not None:
        opts.frame_votes = frame_votes
    for item in options:
        name, value = item.split("=", 1)
        setattr(opts, name, option_value(value))
    stages = {}
    totals = []
    frames = []
    cpus = []
    for _ in range(repeat):
        c0 = time.process_time()
        t0 = time.perf_counter()
        res = _native.decompose(verts, tris, opts)
        totals.append((time.perf_counter() - t0) * 1000.0)
        cpus.append((time.process_time() - c0) * 1000.0)
        for name, ms in res.timings.items():
            stages.setdefault(name, []).append(ms)
        frames.append(frame_ms(dict(res.timings)))
    out = {
        "model": os.path.relpath(path, ROOT),
        "resolution": resolution,
        "faces": int(len(offsets) - 1),
        "parts": int(res.num_parts),
        "stages_ms": {k: statistics.median(v) for k, v in stages.items()},
        "pipeline_ms": statistics.median(totals),
        # CPU time of all threads: on a loaded machine the wall time is mostly waiting.
        "pipeline_cpu_ms": statistics.median(cpus),
        "frame_ms": statistics.median(frames),
        "frame_votes": int(opts.frame_votes),
    }
    occupancy, _, _ = _native.voxelize(verts, tris, resolution=resolution)
    thin_ms = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        _native.thin(occupancy)
        thin_ms.append((time.perf_counter() - t0) * 1000.0)
    out["thin_only_ms"] = statistics.median(thin_ms)
    out["object_voxels"] = int(np.count_nonzero(occupancy))
    # Peak memory of our work, measured before skimage runs.
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if skimage_repeat > 0:
        from skimage.morphology import skeletonize_3d

        sk_ms = []
        for _ in range(skimage_repeat):
            t0 = time.perf_counter()
            skeletonize_3d(occupancy)
            sk_ms.append((time.perf_counter() - t0) * 1000.0)
        out["skimage_skeletonize_3d_ms"] = statistics.median(sk_ms)
        sk = max(out["skimage_skeletonize_3d_ms"], 1e-3)
        out["frame_over_skimage"] = out["frame_ms"] / sk
        out["pipeline_over_skimage"] = out["pipeline_ms"] / sk
    print(json.dumps(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="*", help="mesh files (default: every .off under ../shared/data/psb)")
    ap.add_argument("--resolutions", default="80,128,256")
    ap.add_argument("--repeat", type=int, default=5, help="runs per measurement (median reported)")
    ap.add_argument("--skimage-repeat", type=int, default=1, help="skeletonize_3d runs per grid (0 = skip)")
    ap.add_argument("--frame-votes", type=int, default=None,
                    help="orderings of the shape's axes to decompose in (default: the engine's default)")
    ap.add_argument("--option", action="append", default=[],
                    help="name=value of a top-level DecomposeOptions field (repeatable), e.g. vote_threads=1")
    ap.add_argument("--json", default=os.path.join(ROOT, "out", "bench.json"))
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child[0], int(args.child[1]), args.repeat, args.skimage_repeat, args.frame_votes, args.option)
        return 0

    models = args.models or sorted(glob.glob(os.path.join(DEFAULT_DATA, "*", "*.off")))
    if not models:
        print("no models found; pass --models or provide ../shared/data/psb", file=sys.stderr)
        return 2
    resolutions = [int(r) for r in args.resolutions.split(",")]
    rows = []
    for res in resolutions:
        for path in models:
            cmd = [sys.executable, os.path.abspath(__file__), "--child", path, str(res),
                   "--repeat", str(args.repeat), "--skimage-repeat", str(args.skimage_repeat)]
            if args.frame_votes is not None:
                cmd += ["--frame-votes", str(args.frame_votes)]
            for item in args.option:
                cmd += ["--option", item]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode != 0:
                print(f"FAILED {path} @ {res}: {proc.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
                continue
            row = json.loads(proc.stdout.strip().splitlines()[-1])
            rows.append(row)
            st = row["stages_ms"]
            sk = row.get("skimage_skeletonize_3d_ms")
            ratio = f"{sk / max(st.get('thin', row['thin_only_ms']), 1e-3):.1f}x" if sk else "-"
            fr = f"{row['frame_over_skimage']:.2f}" if sk else "-"
            pr = f"{row['pipeline_over_skimage']:.2f}" if sk else "-"
            print(f"{res:4d} {row['model']:40s} pipeline {row['pipeline_ms']:8.1f} ms "
                  f"(cpu {row['pipeline_cpu_ms']:8.1f} ms)  "
                  f"frame {row['frame_ms']:7.1f} ms  "
                  + " ".join(f"{k}={v:.1f}" for k, v in st.items())
                  + f"  skimage {sk if sk else 0:8.1f} ms (frame/sk {fr}, pipe/sk {pr}, sk/thin {ratio})"
                  + f"  peak {row['peak_rss_mb']:.0f} MB", flush=True)

    print("\nSummary (medians over models):")
    print(f"{'res':>4} {'models':>6} {'pipeline ms':>12} {'cpu ms':>9} {'max ms':>9} {'frame ms':>9} {'thin ms':>8}"
          f" {'skimage ms':>11}"
          f" {'frame/sk':>9} {'pipe/sk':>8} {'sk/thin':>8} {'peak MB':>8}")
    summary = []
    for res in resolutions:
        rr = [r for r in rows if r["resolution"] == res]
        if not rr:
            continue
        pipe = statistics.median(r["pipeline_ms"] for r in rr)
        cpu = statistics.median(r["pipeline_cpu_ms"] for r in rr)
        thin = statistics.median(r["stages_ms"].get("thin", r["thin_only_ms"]) for r in rr)
        sks = [r["skimage_skeletonize_3d_ms"] for r in rr if "skimage_skeletonize_3d_ms" in r]
        sk = statistics.median(sks) if sks else float("nan")
        speed = statistics.median(r["skimage_skeletonize_3d_ms"]
                                  / max(r["stages_ms"].get("thin", r["thin_only_ms"]), 1e-3)
                                  for r in rr if "skimage_skeletonize_3d_ms" in r) if sks else float("nan")
        peak = max(r["peak_rss_mb"] for r in rr)
        mx = max(r["pipeline_ms"] for r in rr)
        frame = statistics.median(r["frame_ms"] for r in rr)
        nan = float("nan")
        frame_sk = statistics.median(r["frame_over_skimage"] for r in rr if "frame_over_skimage" in r) if sks else nan
        pipe_sk = (statistics.median(r["pipeline_over_skimage"] for r in rr if "pipeline_over_skimage" in r)
                   if sks else nan)
        summary.append({"resolution": res, "models": len(rr), "median_pipeline_ms": pipe,
                        "median_pipeline_cpu_ms": cpu, "max_pipeline_ms": mx,
                        "median_frame_ms": frame, "median_thin_ms": thin, "median_skimage_ms": sk,
                        "median_frame_over_skimage": frame_sk, "median_pipeline_over_skimage": pipe_sk,
                        "median_thinning_speedup": speed, "max_peak_rss_mb": peak})
        print(f"{res:4d} {len(rr):6d} {pipe:12.1f} {cpu:9.1f} {mx:9.1f} {frame:9.1f} {thin:8.2f} {sk:11.1f}"
              f" {frame_sk:9.2f} {pipe_sk:8.2f} {speed:7.1f}x {peak:8.0f}")
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"machine": os.uname().nodename, "cpus": os.cpu_count(), "rows": rows, "summary": summary}, f,
                  indent=1)
    print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
