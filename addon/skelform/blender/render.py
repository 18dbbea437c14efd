"""PNG stills of a decomposed model (Workbench): parts coloured per face, skeleton drawn in
front. One camera rule for every model so stills line up on a contact sheet:

* the model is shown Z-up: OBJ files are Y-up by convention and are turned like Blender's OBJ
  importer does, (x, y, z) -> (x, -z, y); OFF files (no convention) and meshes Blender
  imported are shown as stored;
* its bounding sphere (centre of the bounding box, radius = farthest vertex) is framed by a
  perspective camera looking at the centre from a fixed 3/4 view: azimuth 35 degrees from
  the front (-Y) towards +X, elevation 20 degrees, distance so the sphere fills the frame.
"""

import math
import os

import bpy
import numpy as np
from mathutils import Euler, Matrix, Vector

from ..core import palette
from . import mesh_io

CAMERA_AZIMUTH_DEG = 35.0
CAMERA_ELEVATION_DEG = 20.0
CAMERA_LENS_MM = 50.0
SENSOR_MM = 36.0
FRAME_MARGIN = 1.04   # sphere radius * margin fills half the frame
SCENE_NAME = "skelform.render"

Y_UP_TO_Z_UP = Euler((math.pi / 2, 0.0, 0.0)).to_matrix().to_4x4()


X_UP_TO_Z_UP = Euler((0.0, -math.pi / 2, 0.0)).to_matrix().to_4x4()


def display_matrix(up_axis):
    """Rotation that shows the input's `up_axis` ("X", "Y" or "Z") pointing up (+Z)."""
    up = up_axis.upper()
    if up == "Y":
        return Y_UP_TO_Z_UP.copy()
    if up == "X":
        return X_UP_TO_Z_UP.copy()
    return Matrix.Identity(4)


def bounding_sphere(points):
    """Centre of the axis-aligned bounds and the farthest point's distance from it."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    radius = float(np.sqrt(((points - centre) ** 2).sum(axis=1).max())) if len(points) else 1.0
    return centre, max(radius, 1e-9)


def camera_pose(centre, radius):
    """(location, rotation quaternion, clip_start, clip_end) of the fixed 3/4 camera."""
    az, el = math.radians(CAMERA_AZIMUTH_DEG), math.radians(CAMERA_ELEVATION_DEG)
    direction = Vector((math.sin(az) * math.cos(el), -math.cos(az) * math.cos(el), math.sin(el)))
    half_fov = math.atan(SENSOR_MM / 2 / CAMERA_LENS_MM)
    distance = radius * FRAME_MARGIN / math.sin(half_fov)
    location = Vector(centre) + direction * distance
    rotation = (-direction).to_track_quat("-Z", "Y")
    return location, rotation, max(distance - radius * 1.5, distance * 1e-3), distance + radius * 1.5


def _render_scene(size):
    scene = bpy.data.scenes.get(SCENE_NAME) or bpy.data.scenes.new(SCENE_NAME)
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x = scene.render.resolution_y = int(size)
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.use_file_extension = False
    _no_metadata_stamps(scene.render)
    scene.view_settings.view_transform = "Standard"  # colours as given, no Filmic tone curve
    shading = scene.display.shading
    shading.light = "STUDIO"
    shading.color_type = "VERTEX"  # the active CORNER colour attribute
    shading.show_cavity = False
    shading.show_shadows = False
    shading.show_object_outline = False
    shading.show_specular_highlight = False
    scene.display.render_aa = "8"
    world = bpy.data.worlds.get(SCENE_NAME) or bpy.data.worlds.new(SCENE_NAME)
    world.color = (0.86, 0.87, 0.89)
    scene.world = world
    return scene


def _no_metadata_stamps(render):
    """Turn off every metadata stamp (use_stamp_date, _time, _render_time, _frame, _camera,
    _scene, _filename, _memory, ...). Blender writes each enabled one into the PNG as a text
    chunk, and the date and render time make two renders of the same scene differ byte for byte."""
    for name in dir(render):
        if name.startswith("use_stamp") and isinstance(getattr(render, name), bool):
            setattr(render, name, False)


def render_objects_png(path, objects, size, frame_points):
    """Render the given objects (linked into a private scene for the duration) to `path`."""
    scene = _render_scene(size)
    for ob in list(scene.collection.objects):
        scene.collection.objects.unlink(ob)
    cam_data = bpy.data.cameras.new(SCENE_NAME)
    cam = bpy.data.objects.new(SCENE_NAME + ".camera", cam_data)
    try:
        for ob in objects:
            scene.collection.objects.link(ob)
        scene.collection.objects.link(cam)
        centre, radius = bounding_sphere(frame_points)
        location, rotation, clip_start, clip_end = camera_pose(centre, radius)
        cam_data.lens = CAMERA_LENS_MM
        cam_data.sensor_fit = "HORIZONTAL"
        cam_data.sensor_width = SENSOR_MM
        cam_data.clip_start, cam_data.clip_end = clip_start, clip_end
        cam.location = location
        cam.rotation_mode = "QUATERNION"
        cam.rotation_quaternion = rotation
        scene.camera = cam
        tmp = os.path.join(os.path.dirname(os.path.abspath(path)), "." + os.path.basename(path) + ".render.png")
        os.makedirs(os.path.dirname(tmp), exist_ok=True)
        scene.render.filepath = tmp
        bpy.ops.render.render(write_still=True, scene=scene.name)
        if not os.path.exists(tmp):
            raise RuntimeError("Blender did not write the render")
        os.replace(tmp, path)
    finally:
        for ob in list(scene.collection.objects):
            scene.collection.objects.unlink(ob)
        bpy.data.objects.remove(cam)
        bpy.data.cameras.remove(cam_data)


def render_decomposition_png(path, name, mesh, face_labels, result, size, up_axis="auto"):
    """Build the coloured parts mesh and the skeleton for a MeshData + decompose result,
    render them with the fixed camera, then delete them again. up_axis "auto" uses the file
    type's convention (MeshData.up_axis)."""
    matrix = display_matrix(mesh.up_axis if up_axis == "auto" else up_axis)
    verts = np.asarray(mesh.vertices, dtype=np.float64)
    centre, radius = bounding_sphere(verts)
    keep = mesh_io.faces_without_repeats(mesh.face_offsets, mesh.face_indices)
    offsets, indices = mesh_io.select_faces(mesh.face_offsets, mesh.face_indices, keep)
    me = mesh_io.new_mesh(name + ".parts", verts, offsets, indices)
    mesh_io.color_faces_by_part(me, np.asarray(face_labels)[keep], palette.decomposition_colors(result))
    mesh_io.shade_smooth(me)
    parts = bpy.data.objects.new(name + ".parts", me)
    parts.matrix_world = matrix
    objects = [parts]
    skel_me = skeleton_for(name, result, radius)
    skel = None
    if skel_me is not None:
        skel = bpy.data.objects.new(name + ".skeleton", skel_me)
        skel.matrix_world = matrix
        skel.show_in_front = True  # drawn over the surface so the skeleton inside is visible
        objects.append(skel)
    m = np.array(matrix)
    shown = verts @ m[:3, :3].T + m[:3, 3]
    try:
        render_objects_png(path, objects, size, shown)
    finally:
        for ob in objects:
            data = ob.data
            bpy.data.objects.remove(ob)
            bpy.data.meshes.remove(data)


def skeleton_for(name, result, model_radius):
    positions = np.asarray(result.sv_positions, dtype=np.float64).reshape(-1, 3)
    if len(positions) == 0:
        return None
    return mesh_io.skeleton_mesh(name + ".skeleton", positions, result.edges, result.sv_kinds,
                                 tube_radius=model_radius * 0.006, marker_radius=model_radius * 0.02)
