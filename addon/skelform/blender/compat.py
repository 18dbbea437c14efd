"""The one place that switches on Blender's version (docs/extension.md, "4.x API breaks").

The add-on runs as a legacy add-on in Blender 3.4 (Debian; tested here) and as an extension in
Blender 4.2+ (official builds; checked by construction). Code elsewhere calls these helpers
instead of testing ``bpy.app.version`` or ``hasattr`` itself. Every helper takes an optional
``version`` (a ``bpy.app.version``-like tuple) so the branches of later versions can be tested
in 3.4 with stand-in objects (tests/blender/test_compat.py).
"""

import bpy

AUTO_SMOOTH_REMOVED = (4, 1, 0)      # Mesh.use_auto_smooth / auto_smooth_angle gone
EXTENSIONS = (4, 2, 0)               # extensions: bl_ext.<repository>.<id> packages
GREASE_PENCIL_V3 = (4, 3, 0)         # object type 'GREASEPENCIL', bpy.data.grease_pencils_v3
GREASE_PENCIL_V3_ONLY = (5, 0, 0)    # bpy.data.grease_pencils is the v3 collection again
EEVEE_NEXT = (4, 2, 0)               # render engine id BLENDER_EEVEE_NEXT ...
EEVEE_NEXT_RENAMED_BACK = (5, 0, 0)  # ... and BLENDER_EEVEE again from 5.0
MATERIAL_NODES_ALWAYS = (5, 0, 0)    # Material.use_nodes: always True, deprecated (gone in 6.0)


def blender_version(version=None):
    return tuple(version) if version is not None else tuple(bpy.app.version)


# --- meshes -----------------------------------------------------------------------------------

def set_polygon_sizes(me, sizes, version=None):
    """After polygons.foreach_set("loop_start", ...): up to 3.6 loop_total must be written too;
    from 4.0 it is read-only, derived from loop_start. Returns whether it was written."""
    if blender_version(version) >= (4, 0, 0):
        return False
    prop = bpy.types.MeshPolygon.bl_rna.properties.get("loop_total")
    if prop is None or prop.is_readonly:
        return False
    me.polygons.foreach_set("loop_total", sizes)
    return True


def set_sharp_by_angle(me, angle, version=None):
    """Faces already smooth: keep the edges whose faces meet at more than `angle` (radians)
    sharp. Up to 4.0 through auto smooth; from 4.1 (auto smooth removed, normals follow the
    'sharp_edge' attribute) with Mesh.set_sharp_from_angle, which writes that attribute once."""
    if blender_version(version) < AUTO_SMOOTH_REMOVED and hasattr(me, "use_auto_smooth"):
        me.use_auto_smooth = True
        me.auto_smooth_angle = angle
        return "auto_smooth"
    me.set_sharp_from_angle(angle=angle)
    return "sharp_edge"


def use_material_nodes(mat, version=None):
    """Give a new material its node tree (Principled BSDF). Up to 4.x: use_nodes = True creates
    it; from 5.0 every material has one and use_nodes is a deprecated no-op that warns."""
    if blender_version(version) < MATERIAL_NODES_ALWAYS or mat.node_tree is None:
        mat.use_nodes = True
    return mat.node_tree


# --- glTF export ------------------------------------------------------------------------------

def gltf_vertex_color_kwargs(exporter_props):
    """Keyword arguments of bpy.ops.export_scene.gltf that export the active colour attribute.
    `exporter_props`: names of the exporter's properties (its get_rna_type().properties).
    Up to 4.0: export_colors=True. 4.1: no switch (colours only when the material's node tree
    uses them, or the mesh has no material). 4.2+: export_vertex_color='ACTIVE'."""
    if "export_vertex_color" in exporter_props:
        return {"export_vertex_color": "ACTIVE"}
    if "export_colors" in exporter_props:
        return {"export_colors": True}
    return {}


# --- add-on / extension identity --------------------------------------------------------------

def addon_module_name(package=None):
    """The add-on's top-level package: 'skelform' as a legacy add-on, 'bl_ext.<repo>.skelform'
    as a 4.2+ extension. This is the key of context.preferences.addons (AddonPreferences'
    bl_idname must be it) and the argument of bpy.utils.extension_path_user."""
    package = package if package is not None else __package__  # "<top>.blender"
    return package.rpartition(".")[0] if package.endswith(".blender") else package


def is_extension(package=None):
    return addon_module_name(package).startswith("bl_ext.")


def addon_preferences(context, package=None):
    """This add-on's AddonPreferences instance, or None when it has none registered."""
    addon = context.preferences.addons.get(addon_module_name(package))
    return addon.preferences if addon is not None else None


def user_data_dir(create=False, package=None, version=None):
    """A folder for files the add-on keeps between sessions. An extension must not write into
    its own folder (an update replaces it): 4.2+ gives it extension_path_user; a legacy add-on
    uses <user config>/skelform."""
    name = addon_module_name(package)
    if blender_version(version) >= EXTENSIONS and name.startswith("bl_ext.") and \
            hasattr(bpy.utils, "extension_path_user"):
        return bpy.utils.extension_path_user(name, path="", create=create)
    return bpy.utils.user_resource("CONFIG", path=name.rpartition(".")[2], create=create)


# --- Grease Pencil ----------------------------------------------------------------------------

def grease_pencil_object_type(version=None):
    """Object.type of a Grease Pencil object: 'GPENCIL' (v2) up to 4.2, 'GREASEPENCIL' (v3) from 4.3."""
    return "GREASEPENCIL" if blender_version(version) >= GREASE_PENCIL_V3 else "GPENCIL"


def is_grease_pencil(ob):
    return ob is not None and ob.type in ("GPENCIL", "GREASEPENCIL")


def grease_pencil_data(version=None, data=None):
    """The bpy.data collection that new Grease Pencil data of this version lives in: v2
    grease_pencils up to 4.2, grease_pencils_v3 in 4.3-4.5, grease_pencils (v3) from 5.0."""
    data = data if data is not None else bpy.data
    v = blender_version(version)
    if GREASE_PENCIL_V3 <= v < GREASE_PENCIL_V3_ONLY:
        return data.grease_pencils_v3
    return data.grease_pencils


# --- rendering and context --------------------------------------------------------------------

def eevee_engine_id(version=None):
    """scene.render.engine of EEVEE: BLENDER_EEVEE, BLENDER_EEVEE_NEXT in 4.2-4.5, BLENDER_EEVEE from 5.0."""
    v = blender_version(version)
    return "BLENDER_EEVEE_NEXT" if EEVEE_NEXT <= v < EEVEE_NEXT_RENAMED_BACK else "BLENDER_EEVEE"


def temp_override(context, **overrides):
    """Context override for operator calls: context.temp_override (3.2+). Passing a dict as
    the first operator argument was removed in 4.0; never do that."""
    return context.temp_override(**overrides)
