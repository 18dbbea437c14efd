"""What the proxy and decomposition evaluations share: the default model set and the --json output.

The model set: the Princeton benchmark meshes (psb/*/*.off) and the classic models (classic/*.obj)
of the shared data folder (SKELFORM_SHARED_DATA, else ../shared/data beside the repository), then
the repository's own samples/*.obj. Used by eval_rotation.py, eval_budget.py,
check_proxy_bounds.py and eval_ring_twist.py, so their figures are over the same models.
"""
import argparse
import glob
import json
import os

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED_DATA = os.environ.get("SKELFORM_SHARED_DATA") or os.path.join(os.path.dirname(REPO), "shared", "data")


def default_models(data=SHARED_DATA):
    """The shared benchmark and classic meshes under `data`, then the samples (sorted, so runs compare)."""
    models = sorted(glob.glob(os.path.join(data, "psb", "*", "*.off")))
    models += sorted(glob.glob(os.path.join(data, "classic", "*.obj")))
    models += sorted(glob.glob(os.path.join(REPO, "samples", "*.obj")))
    return models


def model_name(path):
    """Category/name of a model (its folder and file stem), as the tables print it."""
    parent = os.path.basename(os.path.dirname(path))
    return "%s/%s" % (parent, os.path.splitext(os.path.basename(path))[0])


def proxy_eval_parser(doc, budgets):
    """The options every proxy evaluation takes: --models (default: default_models()), --budgets
    (comma-separated, default `budgets`), --resolution of the decomposition and --json; the
    script adds its own. Parsed budgets: `budget_list(args)`."""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--models", nargs="*", help="mesh files (default: shared data and samples)")
    ap.add_argument("--budgets", default=budgets, help="d-cylinder budgets, comma-separated")
    ap.add_argument("--resolution", type=int, default=80)
    ap.add_argument("--json", default=None, help="write the figures here")
    return ap


def budget_list(args):
    """--budgets as integers."""
    return [int(b) for b in args.budgets.split(",")]


def write_figures(path, figures):
    """--json: the figures as indented JSON, the folder made if missing."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(figures, f, indent=1)


def parse_fit_options(items):
    """--fit KEY=VALUE ...: keyword options of the native fit_thumbnail (0 / 1 are booleans)."""
    out = {}
    for item in items or []:
        key, _, value = item.partition("=")
        out[key] = bool(int(value)) if value in ("0", "1") else float(value)
    return out


def fit_with_options(shape, budget, options):
    """thumbnail.fit at `budget`, or the native fit_thumbnail with `options` (parse_fit_options)."""
    from skelform import native, thumbnail
    if not options:
        return thumbnail.fit(shape, budget)
    return native.get().fit_thumbnail(shape, int(budget), thumbnail.parse_weights(None), **options).thumbnail
