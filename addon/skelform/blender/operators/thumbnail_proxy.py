"""Thumbnail proxy operators (SPEC "Blender integration") and their sidebar sub-panel.

* Generate Thumbnail Proxy (skelform.generate_proxy): every selected mesh object (modifiers
  applied, world space) -> decompose -> shape descriptor -> fit at the budget -> a new object
  `<source>.proxy` (one mesh, d-cylinders coloured per part; blender/proxy.py). The source is
  never modified. The shape descriptor is cached on the proxy as the custom property
  `skelform_shape` (shape.json text), so re-fitting never touches the mesh again.
* Re-fit Thumbnail (skelform.refit_proxy): the active proxy (or selected proxies) re-fitted from
  its cached descriptor at another budget / weights; only its mesh data is replaced.

Settings live in `Scene.skelform_proxy` (budget, weights); changing the budget in the panel
re-fits the active proxy (update callback). All operators are undoable (REGISTER, UNDO), have a
poll with a message, and report() their errors.
"""

import bpy
from bpy.props import FloatVectorProperty, IntProperty, PointerProperty

from ... import thumbnail
from ...core.errors import BatchError
from ...core.mesh import MeshData
from ...core.pipeline import N_SEG, RESOLUTION_MAX, RESOLUTION_MIN, compute_proxy
from .. import mesh_io, proxy

PROXY_SUFFIX = ".proxy"
SHAPE_PROPERTY = "skelform_shape"
BUDGET_MAX = 500


def _native_problem():
    from .decompose_parts import native_problem
    return native_problem()


def is_proxy(ob):
    return ob is not None and ob.type == "MESH" and ob.get("skelform_result") == "proxy" and SHAPE_PROPERTY in ob


def source_meshes(context):
    """Selected mesh objects that are not Skelform results (parts copies, skeletons, proxies)."""
    return sorted((ob for ob in context.selected_objects if ob.type == "MESH" and not ob.get("skelform_result")),
                  key=lambda o: o.name)


def selected_proxies(context):
    obs = [ob for ob in context.selected_objects if is_proxy(ob)]
    active = context.view_layer.objects.active
    if is_proxy(active) and active not in obs:
        obs.append(active)
    return sorted(obs, key=lambda o: o.name)


def _weights(values):
    return thumbnail.parse_weights(tuple(float(v) for v in values))


def _link_like(new_ob, source):
    collections = list(source.users_collection) or [bpy.context.scene.collection]
    for coll in collections:
        coll.objects.link(new_ob)


def _remove_previous(name, source_name):
    ob = bpy.data.objects.get(name)
    if ob is not None and ob.get("skelform_result") == "proxy" and ob.get("skelform_source") == source_name:
        data = ob.data
        bpy.data.objects.remove(ob)
        if data is not None and data.users == 0:
            bpy.data.meshes.remove(data)


def _set_fit_properties(ob, thumb, fr, budget, weights):
    ob["skelform_budget"] = int(budget)
    ob["skelform_weights"] = [float(w) for w in weights]
    ob["skelform_dcylinders"] = int(thumb.num_dcylinders)
    ob["skelform_dropped_parts"] = [int(p) for p in thumb.dropped_parts]
    ob["skelform_fit_error"] = float(fr.total_error)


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
    _set_fit_properties(ob, thumb, fr, budget, weights)
    _link_like(ob, source)
    return ob


def generate_proxy(context, source, resolution, budget, weights):
    """Synchronous: source object -> `<source>.proxy`. Returns (proxy object, thumbnail)."""
    mesh = prepare_source(context, source)
    result, shape, fr = compute_proxy(mesh, resolution, budget, weights)
    return build_proxy_object(source, result, shape, fr, resolution, budget, weights), fr.thumbnail


def refit_proxy(ob, budget, weights):
    """Re-fit a proxy from its cached shape descriptor (no mesh, no voxels); replaces its mesh
    data only. Returns the thumbnail."""
    text = ob.get(SHAPE_PROPERTY)
    if not isinstance(text, str):
        raise BatchError(f"{ob.name} has no cached shape descriptor ({SHAPE_PROPERTY})")
    shape = thumbnail.shape_from_json(text)
    fr = thumbnail.fit_result(shape, int(budget), weights)
    thumb = fr.thumbnail
    proxy.replace_mesh_data(ob, thumbnail.thumbnail_mesh(thumb, n_seg=N_SEG, quads=True))
    _set_fit_properties(ob, thumb, fr, budget, weights)
    return thumb


def _poll_common(cls, context):
    problem = _native_problem()
    if problem is not None:
        cls.poll_message_set(problem.splitlines()[0])
        return False
    if context.mode != "OBJECT":
        cls.poll_message_set("Switch to Object Mode")
        return False
    return True


class SKELFORM_OT_generate_proxy(bpy.types.Operator):
    """Build a thumbnail proxy of d-cylinders for each selected mesh: a new '<name>.proxy' object
    coloured by part; the original is not modified"""

    bl_idname = "skelform.generate_proxy"
    bl_label = "Generate Thumbnail Proxy"
    bl_options = {"REGISTER", "UNDO"}

    resolution: IntProperty(name="Resolution", description="Voxels along the longest side of each mesh",
                            default=80, min=RESOLUTION_MIN, max=RESOLUTION_MAX)
    budget: IntProperty(name="Budget", description="Number of d-cylinders of the proxy (at least one per kept part)",
                        default=20, min=1, max=BUDGET_MAX)
    weights: FloatVectorProperty(name="Weights", description="Distortion weights w1 (surface), w2 (location), "
                                 "w3 (volume) of Eq. 3.5", size=3, default=(1 / 3, 1 / 3, 1 / 3), min=0.0, max=1.0)

    @classmethod
    def poll(cls, context):
        if not _poll_common(cls, context):
            return False
        if not source_meshes(context):
            cls.poll_message_set("Select one or more mesh objects")
            return False
        return True

    def invoke(self, context, event):
        settings = getattr(context.scene, "skelform_proxy", None)
        if settings is not None:  # the panel's values unless the caller gave them
            if not self.properties.is_property_set("budget"):
                self.budget = settings.budget
            if not self.properties.is_property_set("weights"):
                self.weights = settings.weights
        main = getattr(context.scene, "skelform", None)
        if main is not None and not self.properties.is_property_set("resolution"):
            self.resolution = main.resolution
        if bpy.app.background or context.window is None:
            return self.execute(context)
        return self._start_modal(context)

    def execute(self, context):
        """Synchronous path (background mode, scripts, redo panel)."""
        try:
            weights = _weights(self.weights)
        except ValueError as e:
            self.report({"ERROR"}, f"Skelform: {e}")
            return {"CANCELLED"}
        done, failed = [], []
        for source in source_meshes(context):
            try:
                ob, thumb = generate_proxy(context, source, self.resolution, self.budget, weights)
            except Exception as e:  # core errors carry actionable messages
                failed.append(source.name)
                self.report({"ERROR"}, f"{source.name}: {e}")
                continue
            done.append((source, ob, thumb))
        return self._finish(context, done, failed)

    # Interactive path: decompose + measure + fit on a worker thread (GIL released in the native
    # code), a timer polls progress into the status bar, Esc cancels (as Decompose into Parts).

    def _start_modal(self, context):
        from ... import jobs

        try:
            weights = _weights(self.weights)
        except ValueError as e:
            self.report({"ERROR"}, f"Skelform: {e}")
            return {"CANCELLED"}
        self._failed, self._prepared = [], []
        for source in source_meshes(context):
            try:
                self._prepared.append((source, source.name, prepare_source(context, source)))
            except Exception as e:
                self._failed.append(source.name)
                self.report({"ERROR"}, f"{source.name}: {e}")
        if not self._prepared:
            return {"CANCELLED"}
        self._weights = weights
        meshes = [m for _, _, m in self._prepared]
        resolution, budget = self.resolution, self.budget

        def work(progress, cancel):
            results = []
            for i, mesh in enumerate(meshes):
                try:
                    results.append(compute_proxy(mesh, resolution, budget, weights,
                                                 jobs.sequence_progress(progress, i, len(meshes)), cancel))
                except Exception as e:
                    if cancel.is_cancelled:
                        raise
                    results.append(e)  # this object failed; the others go on
            return results

        self._job = jobs.BackgroundJob(work).start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._job.cancel()
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        done, stage, fraction = self._job.poll()
        context.window_manager.progress_update(int(100 * fraction))
        if context.workspace is not None:
            context.workspace.status_text_set(f"Skelform proxy: {stage or 'starting'} {fraction:.0%}  (Esc to cancel)")
        if not done:
            return {"RUNNING_MODAL"}
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        if self._job.error is not None:
            if self._job.cancelled:
                self.report({"WARNING"}, "Skelform: cancelled")
            else:
                self.report({"ERROR"}, f"Skelform: {self._job.error}")
            return {"CANCELLED"}
        finished = []
        for (source, name, _), res in zip(self._prepared, self._job.result):
            try:
                source.name  # the user may have deleted it meanwhile (ReferenceError)
                if isinstance(res, Exception):
                    raise res
                result, shape, fr = res
                ob = build_proxy_object(source, result, shape, fr, self.resolution, self.budget, self._weights)
                finished.append((source, ob, fr.thumbnail))
            except Exception as e:
                self._failed.append(name)
                self.report({"ERROR"}, f"{name}: {e}")
        return self._finish(context, finished, self._failed)

    def _finish(self, context, done, failed):
        if not done:
            return {"CANCELLED"}
        for source, ob, _ in done:
            source.select_set(False)
            ob.select_set(True)
        context.view_layer.objects.active = done[-1][1]
        summary = ", ".join(f"{ob.name}: {int(t.num_dcylinders)} d-cylinders" for _, ob, t in done)
        self.report({"WARNING"} if failed else {"INFO"}, summary)
        return {"FINISHED"}


class SKELFORM_OT_refit_proxy(bpy.types.Operator):
    """Re-fit the selected thumbnail proxies at another budget from their cached shape
    descriptor (the source mesh is not read again)"""

    bl_idname = "skelform.refit_proxy"
    bl_label = "Re-fit Thumbnail"
    bl_options = {"REGISTER", "UNDO"}

    budget: IntProperty(name="Budget", description="Number of d-cylinders", default=20, min=1, max=BUDGET_MAX)
    weights: FloatVectorProperty(name="Weights", description="Distortion weights w1 (surface), w2 (location), "
                                 "w3 (volume) of Eq. 3.5", size=3, default=(1 / 3, 1 / 3, 1 / 3), min=0.0, max=1.0)

    @classmethod
    def poll(cls, context):
        if not _poll_common(cls, context):
            return False
        if not selected_proxies(context):
            cls.poll_message_set("Select a thumbnail proxy ('<name>.proxy')")
            return False
        return True

    def invoke(self, context, event):
        settings = getattr(context.scene, "skelform_proxy", None)
        if settings is not None:  # the panel's values unless the caller gave them
            if not self.properties.is_property_set("budget"):
                self.budget = settings.budget
            if not self.properties.is_property_set("weights"):
                self.weights = settings.weights
        return self.execute(context)

    def execute(self, context):
        try:
            weights = _weights(self.weights)
        except ValueError as e:
            self.report({"ERROR"}, f"Skelform: {e}")
            return {"CANCELLED"}
        done = []
        for ob in selected_proxies(context):
            try:
                thumb = refit_proxy(ob, self.budget, weights)
            except Exception as e:
                self.report({"ERROR"}, f"{ob.name}: {e}")
                continue
            done.append((ob, thumb))
        if not done:
            return {"CANCELLED"}
        self.report({"INFO"}, ", ".join(f"{ob.name}: {int(t.num_dcylinders)} d-cylinders" for ob, t in done))
        return {"FINISHED"}


def _budget_changed(settings, context):
    """Panel budget changed: re-fit the active proxy right away (cheap: descriptor only)."""
    ob = context.view_layer.objects.active if context.view_layer is not None else None
    if not settings.auto_refit or not is_proxy(ob) or ob.get("skelform_budget") == settings.budget:
        return
    try:
        refit_proxy(ob, settings.budget, _weights(settings.weights))
    except Exception as e:  # no operator to report() from: print, keep the old mesh
        print(f"Skelform: re-fit of {ob.name} failed: {e}")


class SkelformProxySettings(bpy.types.PropertyGroup):
    budget: IntProperty(name="Budget", description="Number of d-cylinders of a thumbnail proxy; changing it "
                        "re-fits the active proxy", default=20, min=1, max=BUDGET_MAX, update=_budget_changed)
    weights: FloatVectorProperty(name="Weights", description="Distortion weights w1 (surface), w2 (location), "
                                 "w3 (volume) of Eq. 3.5", size=3, default=(1 / 3, 1 / 3, 1 / 3), min=0.0, max=1.0)
    auto_refit: bpy.props.BoolProperty(name="Re-fit on Change", description="Changing the budget re-fits the "
                                       "active proxy", default=True)


class SKELFORM_PT_proxy(bpy.types.Panel):
    bl_label = "Thumbnail Proxy"
    bl_idname = "SKELFORM_PT_proxy"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Skelform"
    bl_parent_id = "SKELFORM_PT_main"

    @classmethod
    def poll(cls, context):
        return _native_problem() is None and getattr(context.scene, "skelform_proxy", None) is not None

    def draw(self, context):
        layout = self.layout
        settings = context.scene.skelform_proxy
        col = layout.column()
        col.prop(settings, "budget")
        col.prop(settings, "weights")
        col.prop(settings, "auto_refit")
        op = layout.operator(SKELFORM_OT_generate_proxy.bl_idname, icon="MESH_CYLINDER")
        op.budget = settings.budget
        op.weights = settings.weights
        main = getattr(context.scene, "skelform", None)
        if main is not None:
            op.resolution = main.resolution
        op = layout.operator(SKELFORM_OT_refit_proxy.bl_idname, icon="FILE_REFRESH")
        op.budget = settings.budget
        op.weights = settings.weights
        ob = context.view_layer.objects.active
        if is_proxy(ob):
            layout.label(text=f"{ob.name}: {ob.get('skelform_dcylinders', '?')} d-cylinders")
            dropped = list(ob.get("skelform_dropped_parts", []))
            if dropped:
                layout.label(text=f"dropped parts: {', '.join(str(p) for p in dropped)}", icon="INFO")


classes = (SkelformProxySettings, SKELFORM_OT_generate_proxy, SKELFORM_OT_refit_proxy, SKELFORM_PT_proxy)


def _menu_entry(self, context):
    self.layout.operator(SKELFORM_OT_generate_proxy.bl_idname)
    self.layout.operator(SKELFORM_OT_refit_proxy.bl_idname)


def register():
    """Called by skelform.blender.register() after the main panel (the sub-panel's parent)."""
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.skelform_proxy = PointerProperty(type=SkelformProxySettings)
    bpy.types.VIEW3D_MT_object.append(_menu_entry)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(_menu_entry)
    del bpy.types.Scene.skelform_proxy
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)


__all__ = ["generate_proxy", "refit_proxy", "is_proxy", "classes", "register", "unregister"]
