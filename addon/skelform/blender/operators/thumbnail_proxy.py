"""Thumbnail proxy operators: Generate Thumbnail Proxy and Re-fit Thumbnail.

* Generate Thumbnail Proxy (skelform.generate_proxy): every selected mesh object (modifiers
  applied, world space) -> decompose -> shape descriptor -> fit at the budget -> a new object
  `<source>.proxy` (one mesh, d-cylinders coloured per part; blender/proxy.py). The source is
  never modified. The shape descriptor is cached on the proxy as the custom property
  `skelform_shape` (shape.json text), so re-fitting never touches the mesh again.
* Re-fit Thumbnail (skelform.refit_proxy): the active proxy (or selected proxies) re-fitted from
  its cached descriptor at another budget / weights; only its mesh data is replaced.

Settings live in `Scene.skelform.proxy` (budget, weights; blender/properties.py); changing the
budget or a weight in the panel re-fits the active proxy (properties.proxy_settings_changed).
All operators are undoable (REGISTER, UNDO: the redo panel and F9 re-run execute() with the new values), have a
poll with a message, and report() their errors.
"""

import bpy
from bpy.props import BoolProperty

from ... import thumbnail
from ...core import progress_words, wording
from ...core.errors import BatchError
from ...core.mesh import MeshData
from ...core.pipeline import N_SEG, compute_proxy  # noqa: F401 - compute_proxy: the worker-thread half
from .. import mesh_io, properties, proxy, redo_memory, refit
# The proxy object's fit (blender/refit.py), used here and imported from here by the panels.
from ..refit import SHAPE_PROPERTY, fitted_with, is_proxy, parse_weights, refit_proxy, selected_proxies  # noqa: F401
from ..common import (ModalJobMixin, budget_property, draw_weights, no_source_message, poll_objects, remove_object,
                      resolution_property, source_meshes, take_panel_settings, warn_open_surface, weights_property)

PROXY_SUFFIX = ".proxy"


def _remove_previous(name, source_name):
    ob = bpy.data.objects.get(name)
    if ob is not None and ob.get("skelform_result") == "proxy" and ob.get("skelform_source") == source_name:
        remove_object(ob)


def prepare_source(context, source):
    """Main thread: world-space arrays of the evaluated source (modifiers applied); nothing is
    created or modified."""
    depsgraph = context.evaluated_depsgraph_get()
    verts, offsets, indices = mesh_io.evaluated_world_arrays([source], depsgraph)
    if len(offsets) < 2:
        raise BatchError("the mesh has no faces")
    return MeshData(vertices=verts, face_offsets=offsets, face_indices=indices)


def build_proxy_object(source, result, shape, fr, resolution, budget, weights):
    """Main thread: `<source>.proxy` (replacing an earlier proxy of the same source), linked
    into the source's collections; world coordinates, identity transform."""
    thumb = fr.thumbnail
    name = source.name + PROXY_SUFFIX
    _remove_previous(name, source.name)
    me = proxy.build_proxy_mesh(name, thumbnail.thumbnail_mesh(thumb, n_seg=N_SEG, quads=True))
    ob = bpy.data.objects.new(name, me)
    ob["skelform_source"] = source.name
    ob["skelform_result"] = "proxy"
    ob["skelform_resolution"] = int(resolution)
    ob["skelform_num_parts"] = int(result.num_parts)
    ob[SHAPE_PROPERTY] = thumbnail.shape_to_json(shape)
    refit.set_fit_properties(ob, thumb, fr, budget, weights)
    from .. import proxy_link  # proxies as scene objects (blender/proxy_link.py)

    proxy_link.attach_new_proxy(ob, source, result, bpy.context)  # collection, parent, colours
    return ob


def generate_proxy(context, source, resolution, budget, weights, warn=None):
    """Synchronous: source object -> `<source>.proxy`. Returns (proxy object, thumbnail). `warn`:
    an operator to report an open surface to."""
    mesh = prepare_source(context, source)
    if warn is not None:
        warn_open_surface(warn, source.name, mesh)
    result, shape, fr = compute_proxy(mesh, resolution, budget, weights)
    return build_proxy_object(source, result, shape, fr, resolution, budget, weights), fr.thumbnail


def dropped_sentence(ob):
    """The proxy's left-out parts in words (core.wording), or None."""
    return wording.dropped_parts_sentence(ob.get("skelform_num_parts", 0), ob.get("skelform_dropped_parts", []),
                                          ob.get("skelform_budget", 0))


def fit_summary(fits):
    """Report line of fitted proxies [(object, thumbnail)]: counts, and the parts a budget left out."""
    lines = []
    for ob, thumb in fits:
        line = f"{ob.name}: {wording.count(thumb.num_dcylinders, 'd-cylinder')}"
        dropped = dropped_sentence(ob)
        lines.append(line + (f" ({dropped})" if dropped else ""))
    return ", ".join(lines)


def _parsed_weights(op):
    """The operator's weights normalised, or None after reporting why they are unusable."""
    try:
        return parse_weights(op.weights)
    except ValueError as e:
        op.report({"ERROR"}, f"Skelform: {e}")
        return None


class SKELFORM_OT_generate_proxy(ModalJobMixin, bpy.types.Operator):
    """Build a thumbnail proxy of d-cylinders for each selected mesh: a new '<name>.proxy' object
    colored by part; the original is hidden, never modified"""

    bl_idname = "skelform.generate_proxy"
    bl_label = "Generate Thumbnail Proxy"
    bl_options = {"REGISTER", "UNDO"}

    job_label = "Skelform proxy"
    job_stages = progress_words.PROXY_STAGES

    resolution: resolution_property()
    budget: budget_property("Number of d-cylinders of the proxy (at least one per kept part)")
    weights: weights_property()

    @classmethod
    def poll(cls, context):
        return poll_objects(cls, context, source_meshes, no_source_message)

    def draw(self, context):
        """Redo panel / F9: the weights labelled (not three bare numbers)."""
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "resolution")
        layout.prop(self, "budget")
        draw_weights(layout, self)

    def invoke(self, context, event):
        take_panel_settings(self, context, ("budget", "weights"))
        main = properties.group(context.scene)
        if main is not None and not self.properties.is_property_set("resolution"):
            self.resolution = main.resolution
        if bpy.app.background or context.window is None:
            return self.execute(context)
        return self._start_modal(context)

    def execute(self, context):
        """Synchronous path (background mode, scripts, redo panel / F9): the whole job, to the end."""
        job = self._weights_and_sources(context, redo=True)
        if job is None:
            return {"CANCELLED"}
        weights, sources = job
        done = self.prepare_items(sources, lambda source: (source, *generate_proxy(
            context, source, self.resolution, self.budget, weights, warn=self)))
        return self._finish(context, done, self._failed)

    def _weights_and_sources(self, context, redo=False):
        """(weights normalised, source meshes), or None after reporting why there is nothing to
        do (unusable weights, a job already running on a source). redo: first, after an undo
        for a redo (F9), put the panel back as it was before that undo."""
        if redo:
            redo_memory.keep_panel_settings(context, properties.set_panel_quietly)
        weights = _parsed_weights(self)
        if weights is None:
            return None
        sources = source_meshes(context)
        return None if self.busy(sources) else (weights, sources)

    # Interactive path: decompose + measure + fit on a worker thread, a timer polls progress into
    # the status bar, Esc cancels (common.ModalJobMixin, as Decompose into Parts).

    def _start_modal(self, context):
        job = self._weights_and_sources(context)
        if job is None:
            return {"CANCELLED"}
        weights, sources = job

        def prepare(source):
            mesh = prepare_source(context, source)
            warn_open_surface(self, source.name, mesh)
            return (source, source.name, mesh)

        items = self.prepare_items(sources, prepare)
        if not items:
            return {"CANCELLED"}
        self._weights = weights
        resolution, budget = self.resolution, self.budget
        return self.start_job(context, items, lambda item, progress, cancel: compute_proxy(
            item[2], resolution, budget, weights, progress, cancel))

    def job_items_done(self, context, items, results):
        def build(item, res):
            source = item[0]
            result, shape, fr = res
            ob = build_proxy_object(source, result, shape, fr, self.resolution, self.budget, self._weights)
            return (source, ob, fr.thumbnail)

        return self._finish(context, self.build_each(items, results, build), self._failed)

    def _finish(self, context, done, failed):
        return self.show_results(context, done, failed, fit_summary([(ob, t) for _, ob, t in done]))


class SKELFORM_OT_refit_proxy(bpy.types.Operator):
    """Re-fit the selected thumbnail proxies at another budget from their cached shape
    descriptor (the source mesh is not read again)"""

    bl_idname = "skelform.refit_proxy"
    bl_label = "Re-fit Thumbnail"
    bl_options = {"REGISTER", "UNDO"}

    budget: budget_property()
    weights: weights_property()
    # Re-fit on Change (properties.proxy_settings_changed) re-fits the active proxy only, as the panel shows it.
    only_active: BoolProperty(name="Active Proxy Only", default=False, options={"HIDDEN", "SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return poll_objects(cls, context, selected_proxies, "Select a thumbnail proxy ('<name>.proxy')")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "budget")
        draw_weights(layout, self)

    def invoke(self, context, event):
        take_panel_settings(self, context, ("budget", "weights"))
        return self.execute(context)

    def execute(self, context):
        # F9: the panel as before the redo's undo
        redo_memory.keep_panel_settings(context, properties.set_panel_quietly)
        weights = _parsed_weights(self)
        if weights is None:
            return {"CANCELLED"}
        done = []
        active = context.view_layer.objects.active
        targets = [active] if self.only_active and is_proxy(active) else selected_proxies(context)
        for ob in targets:
            try:
                thumb = refit_proxy(ob, self.budget, weights)
            except Exception as e:
                self.report({"ERROR"}, f"{ob.name}: {e}")
                continue
            done.append((ob, thumb))
        if not done:
            return {"CANCELLED"}
        settings = properties.group(context.scene, "proxy")
        if settings is not None:  # the panel shows the active proxy's own budget and weights
            properties.match_settings_to(settings, active)
        self.report({"INFO"}, fit_summary(done))
        return {"FINISHED"}


classes = (SKELFORM_OT_generate_proxy, SKELFORM_OT_refit_proxy)
register, unregister = bpy.utils.register_classes_factory(classes)
