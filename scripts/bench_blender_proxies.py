"""Time Generate Thumbnail Proxy on many selected objects in Blender, then Re-fit and Export
Collision Hulls on the results.

    blender --background --factory-startup --python-exit-code 1 \
        --python scripts/bench_blender_proxies.py -- [--objects 10] [--resolution 80] [--budget 20]

The objects are the bundled samples (samples/*.obj) repeated in turn, each placed, rotated and
scaled differently (so the world-space path is timed) and given an Array modifier (two copies)
on every second one (so the evaluated-mesh path is timed too). All are selected and the
operator runs once through its synchronous path, as in a script or headless run (the
interactive path runs the same work on a worker thread). Prints the wall times.
"""

import argparse
import glob
import os
import sys
import time

import bpy
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import skelform  # noqa: E402
from skelform import api  # noqa: E402
from skelform.blender import mesh_io  # noqa: E402


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="bench_blender_proxies.py")
    ap.add_argument("--objects", type=int, default=10)
    ap.add_argument("--resolution", type=int, default=80)
    ap.add_argument("--budget", type=int, default=20)
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    skelform.register()
    samples = sorted(glob.glob(os.path.join(ROOT, "samples", "*.obj")))
    obs, faces = [], 0
    for k in range(args.objects):
        path = samples[k % len(samples)]
        verts, offsets, indices = api.read_mesh(path)
        name = "%s_%02d" % (os.path.splitext(os.path.basename(path))[0], k)
        ob = bpy.data.objects.new(name, mesh_io.new_mesh(name, np.asarray(verts), offsets, indices))
        bpy.context.scene.collection.objects.link(ob)
        ob.location = (3.0 * k, 0.0, 0.0)
        ob.rotation_euler = (0.1 * k, 0.0, 0.2 * k)
        ob.scale = (1.0 + 0.1 * k,) * 3
        if k % 2:  # (a Subdivision Surface modifier took Blender 4 s per object to evaluate here)
            mod = ob.modifiers.new("Array", "ARRAY")
            mod.count = 2
            mod.relative_offset_displace = (1.1, 0.0, 0.0)
        obs.append(ob)
    bpy.context.view_layer.update()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for ob in obs:
        faces += len(ob.evaluated_get(depsgraph).data.polygons)
    for ob in bpy.context.view_layer.objects:
        ob.select_set(ob in obs)
    bpy.context.view_layer.objects.active = obs[-1]
    t_setup = time.perf_counter() - t_start

    t0 = time.perf_counter()
    status = bpy.ops.skelform.generate_proxy(resolution=args.resolution, budget=args.budget)
    t_generate = time.perf_counter() - t0
    proxies = [bpy.data.objects.get(ob.name + ".proxy") for ob in obs]
    made = [p for p in proxies if p is not None]

    for ob in bpy.context.view_layer.objects:
        ob.select_set(ob in made)
    bpy.context.view_layer.objects.active = made[-1]
    t0 = time.perf_counter()
    bpy.ops.skelform.refit_proxy(budget=2 * args.budget)
    t_refit = time.perf_counter() - t0

    t0 = time.perf_counter()
    hulls = 0
    for p in made:
        bpy.context.view_layer.objects.active = p
        bpy.ops.skelform.export_collision(segments=12)
        hulls += sum(1 for o in bpy.data.objects if o.get("skelform_result") == "collision"
                     and o.get("skelform_source") == p["skelform_source"])
    t_hulls = time.perf_counter() - t0

    print("bench_blender_proxies: %d objects (%d evaluated faces), resolution %d, budget %d"
          % (len(obs), faces, args.resolution, args.budget))
    print("  scene set-up (read samples, make objects, evaluate modifiers): %.2f s" % t_setup)
    print("  generate proxies (one operator call, %s): %.2f s total, %.2f s per object, %d proxies"
          % ("/".join(sorted(status)), t_generate, t_generate / len(obs), len(made)))
    print("  re-fit all %d at budget %d: %.3f s (%.1f ms per proxy)"
          % (len(made), 2 * args.budget, t_refit, 1000 * t_refit / max(len(made), 1)))
    print("  collision hulls for all: %.3f s, %d hulls" % (t_hulls, hulls))
    sys.stdout.flush()
    return 0 if len(made) == len(obs) else 1


sys.exit(main())
