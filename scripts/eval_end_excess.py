"""How far the ends of a proxy's parts stand out of their source (no Blender needed).

    /usr/bin/python3 scripts/eval_end_excess.py [--models PATH...] [--budgets 7,20,50]
        [--resolution 80] [--grid 160] [--fit KEY=VALUE ...] [--json out/eval/end_excess.json]

For every model (default: eval_models.default_models, as check_proxy_bounds.py) the mesh is decomposed at --resolution,
measured once and fitted at every budget. Every end of every thumbnail part (its first and last
ring) is sampled: a flat end on its disc (the rim at 32 points and a circle at half the radii), a
capped end on its dome (4 latitudes x 32 points and the apex). A point's excess is its distance
to the source's solid (voxelized at --grid cells along the longest side; 0 inside), over the
source's bounding-box diagonal; an end's excess is the largest of its points'. Prints per model
the worst end at each budget (part id, first/last ring, flat or dome) and a summary: the worst
end, the mean over models of their worst end, and how many ends stand out by more than 0.02 and
0.03 of the diagonal. `--fit` passes keyword options to the native fit_thumbnail (e.g.
pull_flat_ends=0) to measure a rule's effect. docs/thumbnails.md, "Proxies inside their source".
"""
import os
import sys

import numpy as np
from scipy import ndimage

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from eval_models import (  # noqa: E402
    budget_list, default_models, fit_with_options, model_name, parse_fit_options, proxy_eval_parser, write_figures)

AROUND = 32
PAD = 8  # voxels of outside kept round the grid, so points near the source get exact distances


def outside_distance_field(vertices, triangles, grid):
    """(distance per voxel to the solid, 0 inside; origin; voxel size) on a padded grid, indexed
    [z, y, x] like the native occupancy (thumbnail_baselines.grid_points)."""
    from skelform import native
    occ, origin, vsize = native.get().voxelize(vertices, triangles, resolution=grid)
    occ = np.pad(np.asarray(occ).astype(bool), PAD)
    dist = ndimage.distance_transform_edt(~occ) * vsize
    return dist, np.asarray(origin, np.float64) - PAD * vsize, float(vsize)


def point_excess(points, field):
    """Distance of each world point to the solid (nearest voxel centre of the field; beyond the
    grid, the distance to the grid's edge is added)."""
    dist, origin, vsize = field
    ijk = (points - origin) / vsize  # voxel centres at origin + index * vsize, x fastest
    clamped = np.clip(np.rint(ijk), 0, np.array(dist.shape[::-1]) - 1)
    beyond = np.linalg.norm((ijk - clamped) * vsize, axis=1)
    idx = clamped.astype(int)
    return dist[idx[:, 2], idx[:, 1], idx[:, 0]] + np.where(beyond > vsize, beyond, 0.0)


def end_points(part, end):
    """World points on the end's surface: its flat disc or its dome."""
    rings = np.asarray(part["rings"], np.float64)
    x, cy, cz, a, b = rings[0] if end == 0 else rings[-1]
    depth = float(part["caps"][end])
    sign = -1.0 if end == 0 else 1.0
    phi = np.linspace(0, 2 * np.pi, AROUND, endpoint=False)
    local = []
    if depth > 0:
        for lat in np.linspace(0, np.pi / 2, 5)[:-1]:
            local.append(np.stack([np.full(AROUND, x + sign * depth * np.sin(lat)),
                                   cy + a * np.cos(lat) * np.cos(phi), cz + b * np.cos(lat) * np.sin(phi)], 1))
        local.append(np.array([[x + sign * depth, cy, cz]]))
    else:
        for s in (1.0, 0.5):
            local.append(np.stack([np.full(AROUND, x), cy + s * a * np.cos(phi), cz + s * b * np.sin(phi)], 1))
    local = np.concatenate(local)
    rot = np.asarray(part["rotation"], np.float64)
    return np.asarray(part["origin"], np.float64) + local @ rot.T


def model_ends(path, budgets, resolution, grid, options):
    """{budget: [(excess, part id, end, 'flat'|'dome'), ...]} of one model."""
    from skelform import api, native, thumbnail
    vertices, offsets, indices = api.read_mesh(path)
    vertices = np.asarray(vertices, np.float64)
    triangles, _ = native.get().triangulate(offsets, indices)
    result = api.decompose(vertices, (offsets, indices), resolution=resolution)
    shape = thumbnail.shape_from_decomposition(result)
    field = outside_distance_field(vertices, triangles, grid)
    diag = float(np.linalg.norm(vertices.max(0) - vertices.min(0)))
    out = {}
    for b in budgets:
        ends = []
        for part in fit_with_options(shape, b, options).parts:
            for end in (0, 1):
                e = float(point_excess(end_points(part, end), field).max()) / diag
                ends.append((e, int(part["id"]), end, "dome" if part["caps"][end] > 0 else "flat"))
        out[b] = sorted(ends, reverse=True)
    return out


def main(argv=None):
    ap = proxy_eval_parser(__doc__, "7,20,50")
    ap.add_argument("--grid", type=int, default=160)
    ap.add_argument("--fit", nargs="*", default=[])
    args = ap.parse_args(argv)
    budgets = budget_list(args)
    options = parse_fit_options(args.fit)
    figures = {}
    for path in args.models or default_models():
        ends = model_ends(path, budgets, args.resolution, args.grid, options)
        name = model_name(path)
        figures[name] = {str(b): ends[b] for b in budgets}
        cells = ["B%d %.3f (part %d %s %s)" % ((b,) + tuple(ends[b][0])) for b in budgets]
        print("%-55s %s" % (name, "  ".join(cells)), flush=True)
    for b in budgets:
        worst = [v[str(b)][0] for v in figures.values()]
        every = [e[0] for v in figures.values() for e in v[str(b)]]
        top = max(worst)
        where = [k for k, v in figures.items() if v[str(b)][0] == top][0]
        print("budget %d: worst end %.3f (%s part %d), mean of the models' worst %.4f, ends > 0.02: %d, > 0.03: %d"
              % (b, top[0], where, top[1], float(np.mean([w[0] for w in worst])),
                 sum(e > 0.02 for e in every), sum(e > 0.03 for e in every)))
    if args.json:
        write_figures(args.json, figures)
    return 0


if __name__ == "__main__":
    sys.exit(main())
