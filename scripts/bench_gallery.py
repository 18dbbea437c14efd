#!/usr/bin/env python3
"""Gallery figures (docs/gallery.md "Measured"): first-frame time, fps and page weight of the web
gallery at N thumbnails in headless Chromium.

    /usr/bin/python3 scripts/bench_gallery.py DIR [--counts 100,500]

DIR is a batch output folder (with report.json and thumb_<B>.skt files). For every count N a
gallery of N models is synthesised in DIR/bench_<N>/ by replicating DIR's models' descriptors
(names "<name> #k"; stills point back into DIR), then tests/web/measure.mjs opens each one and
prints one JSON line; this script prints a summary table. Needs scripts/setup_web.sh.
"""

import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

from skelform.batch.gallery import collect_models, write_gallery_files  # noqa: E402


def synthesise(output, count):
    with open(os.path.join(output, "report.json"), encoding="utf-8") as f:
        records = json.load(f)["models"]
    budgets, models = collect_models(output, records)
    if not models:
        raise SystemExit("bench_gallery: no model with thumbnails in %s" % output)
    target = os.path.join(output, "bench_%d" % count)
    os.makedirs(target, exist_ok=True)
    out = []
    for k in range(count):
        m = dict(models[k % len(models)])
        m["name"] = "%s #%d" % (m["name"], k + 1)
        m["dir"] = "../" + m["dir"]
        out.append(m)
    return write_gallery_files(target, budgets, out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("output", metavar="DIR")
    ap.add_argument("--counts", default="100,500")
    ap.add_argument("--synthesise-only", action="store_true", help="write DIR/bench_<N>/ and print their paths")
    args = ap.parse_args(argv)
    pages = [synthesise(args.output, int(n)) for n in args.counts.split(",")]
    if args.synthesise_only:
        print("\n".join(pages))
        return 0
    proc = subprocess.run(["node", os.path.join(ROOT, "tests", "web", "measure.mjs")] + pages,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        return proc.returncode
    print("%6s %14s %10s %10s %10s %10s %8s %12s" % ("models", "first frame", "(context)", "orbit fps", "all fps",
                                                     "scroll fps", "visible", "page bytes"))
    for line in proc.stdout.splitlines():
        if not line.startswith("{"):
            continue
        r = json.loads(line)
        print("%6d %11.0f ms %7.0f ms %10.1f %10.1f %10.1f %8d %12d" % (
            r["models"], r["firstFrameMs"], r["contextMs"], r["orbit"]["fps"], r["all"]["fps"], r["scroll"]["fps"],
            r["orbit"]["visible"], r["pageBytes"]))
        if r["problems"]:
            print("   problems:", "; ".join(r["problems"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
