#!/usr/bin/python3
"""What a low budget keeps: parts left out against parts kept, by surface area.

    /usr/bin/python3 scripts/eval_budget.py                  # shared data + samples at budget 7
    /usr/bin/python3 scripts/eval_budget.py --budget 5 --models samples/quadruped.obj

Every model is decomposed, measured and fitted at --budget d-cylinders. A part is *kept* when
d-cylinders of its own cover it (a thumbnail part, or a member of a limb fitted as one), *merged*
when the fit folded it into the part it protrudes from, *dropped* when nothing covers it. A
model violates the budget order (docs/thumbnails.md, *What a budget keeps*) when it drops a part
whose surface area is over twice that of a kept part; the second count also treats merged parts
as left out; the third compares with the kept thumbnail parts as units (a limb fitted whole
with all its pieces' area, a part with what was merged into it). Printed per model (the worst pair) and in total.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from eval_models import REPO, default_models, model_name, write_figures  # noqa: E402
from eval_models import SHARED_DATA as DEFAULT_DATA  # noqa: E402
from eval_segmentation import load_api, parse_option  # noqa: E402


def budget_figures(api, thumb, path, budget, resolution, options):
    r = api.decompose_file(path, resolution=resolution, **options)
    shape = thumb.shape_from_decomposition(r)
    fit = thumb.fit_result(shape, budget)
    doc = json.loads(thumb.shape_to_json(shape))
    area = {int(p["id"]): float(p["area"]) for p in doc["parts"] if p.get("slices")}
    limbs = {int(l["id"]): [int(m) for m in l.get("members", [])] for l in doc.get("limbs", [])}
    t = fit.thumbnail
    kept = set()
    unit_area = {}  # thumbnail part id -> area of all it covers (limb members, merged parts)
    ids = [int(p["id"]) for p in t.parts]
    for pid in ids:
        merged_here = {m for m, host in fit.merged_parts if host == pid}
        members = set(limbs.get(pid, [pid])) - merged_here
        # A limb id is also its first piece's id: a thumbnail part stands for its limb only when
        # that limb's members are not thumbnail parts themselves.
        if pid in limbs and any(q in limbs[pid] and q != pid for q in ids):
            members = {pid}
        kept |= members & set(area)
        unit_area[pid] = sum(area.get(m, 0.0) for m in members | merged_here)
    dropped = set(t.dropped_parts) & set(area)
    merged = {m for m, _ in fit.merged_parts} & set(area)
    kept -= dropped | merged

    def worst(left):
        best = None
        for d in sorted(left):
            for k in sorted(kept):
                if area[d] > 2.0 * area[k] and (best is None or area[d] / area[k] > best[2]):
                    best = (d, k, area[d] / area[k])
        return best

    # The same per unit: a dropped part against the smallest thumbnail part (all it covers).
    unit_worst = None
    if unit_area and dropped:
        k = min(sorted(unit_area), key=lambda q: unit_area[q])
        d = max(sorted(dropped), key=lambda q: area[q])
        if area[d] > 2.0 * unit_area[k]:
            unit_worst = (d, k, area[d] / unit_area[k])
    return {"model": model_name(path), "worst_unit": unit_worst, "parts": len(area), "kept": sorted(kept),
            "dropped": sorted(dropped),
            "merged": sorted(merged), "areas": {str(k): v for k, v in sorted(area.items())},
            "worst_dropped": worst(dropped), "worst_left_out": worst(dropped | merged)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=DEFAULT_DATA)
    ap.add_argument("--models", nargs="*", default=None)
    ap.add_argument("--budget", type=int, default=7)
    ap.add_argument("--resolution", type=int, default=80)
    ap.add_argument("--addon", default=os.path.join(REPO, "addon"))
    ap.add_argument("--option", action="append", type=parse_option, default=[],
                    help="name=value of a decomposition option (repeatable), e.g. align_to_shape=false")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    api = load_api(args.addon)
    options = dict(args.option)
    from skelform import thumbnail as thumb  # noqa: E402

    rows = []
    print("%-26s %5s %5s %5s %5s  %s"
          % ("model", "parts", "kept", "merg", "drop", "worst left out (id area / kept id area)"))
    for path in args.models or default_models(args.data):
        row = budget_figures(api, thumb, path, args.budget, args.resolution, options)
        rows.append(row)
        w = row["worst_left_out"]
        note = ""
        if w:
            note = "%d %.4g / %d %.4g%s" % (w[0], row["areas"][str(w[0])], w[1], row["areas"][str(w[1])],
                                           " (dropped)" if row["worst_dropped"] else " (merged)")
        print("%-26s %5d %5d %5d %5d  %s" % (row["model"], row["parts"], len(row["kept"]), len(row["merged"]),
                                             len(row["dropped"]), note), flush=True)
    n_drop = sum(1 for r in rows if r["worst_dropped"])
    n_left = sum(1 for r in rows if r["worst_left_out"])
    n_unit = sum(1 for r in rows if r["worst_unit"])
    print("budget %d: %d of %d models drop a part over twice the area of a kept one; %d counting merged parts as "
          "left out; %d dropping a part over twice the area of a kept thumbnail part (a limb fitted whole "
          "counted with all its pieces)" % (args.budget, n_drop, len(rows), n_left, n_unit))
    if args.json:
        write_figures(args.json, {"budget": args.budget, "violations_dropped": n_drop, "violations_left_out": n_left,
                                  "violations_units": n_unit, "models": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
