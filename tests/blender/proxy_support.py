"""What the proxy-object tests share (test_proxy_objects.py, test_collision_hulls.py): objects
removed after each test, the sample source placed in the
world, and Generate Thumbnail Proxy on it. The fixtures are plain functions here, made fixtures
by each test module; the add-on's registration is conftest's `registered` fixture."""

import os

import bpy
import numpy as np

from conftest import ROOT
from skelform import api
from skelform.blender import compat, mesh_io

SAMPLE = os.path.join(ROOT, "samples", "quadruped.obj")
RES = 40  # voxels: enough for the quadruped's legs, quick


def remove(obs):
    for o in list(obs):
        try:
            data = o.data
        except ReferenceError:
            continue
        bpy.data.objects.remove(o)
        if isinstance(data, bpy.types.Mesh) and data.users == 0:
            bpy.data.meshes.remove(data)


def clean(registered):
    """Every object a test made is removed afterwards."""
    before = set(bpy.data.objects)
    yield
    remove([o for o in bpy.data.objects if o not in before])


def sample_object(name):
    verts, offsets, indices = api.read_mesh(SAMPLE)
    me = mesh_io.new_mesh(name, np.asarray(verts), offsets, indices)
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def select_only(*obs):
    for o in compat.view_layer_objects(bpy.context.view_layer):
        o.select_set(False)
    for o in obs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = obs[-1]


def world_vertices(ob):
    me = ob.data
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    m = np.array(ob.matrix_world)
    return co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


def generate(src, budget=9, **kw):
    src.hide_set(False)  # an earlier proxy may have hidden it (a hidden object cannot be selected)
    select_only(src)
    assert bpy.ops.skelform.generate_proxy(resolution=RES, budget=budget, **kw) == {"FINISHED"}
    return bpy.data.objects[src.name + ".proxy"]


def placed(name):
    src = sample_object(name)
    src.location = (0.5, -1.0, 0.25)
    src.rotation_euler = (0.3, -0.2, 0.9)
    src.scale = (1.5, 0.8, 1.2)
    bpy.context.view_layer.update()
    return src
