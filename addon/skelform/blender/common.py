"""What every Skelform operator shares: the one modal-job mixin (background job, timer,
progress, Esc), the native-module check, the selection of source meshes and the properties
that operators and panel settings both show. bpy code only.

Long operators run their native work on a worker thread (skelform.jobs.BackgroundJob; the GIL is
released in the native code and the thread never touches bpy) while a modal timer copies its
progress into the status bar; Esc cancels. Modal handlers and timers never run in
``--background`` (docs/blender.md), so every operator keeps ``execute()`` as its synchronous
path and ``invoke()`` falls back to it there.
"""

import bpy
from bpy.props import FloatVectorProperty, IntProperty

from .. import native
from ..core.pipeline import RESOLUTION_MAX, RESOLUTION_MIN

TIMER_INTERVAL_S = 0.1
BUDGET_MAX = 500


def native_problem():
    """None when the compiled core imported, else the one actionable message."""
    if native.available():
        return None
    return native.error_message() or "Skelform: the compiled module is unavailable; run scripts/setup.sh"


def result_source(ob):
    """The source mesh object a Skelform result (`.parts` copy, `.skeleton`, `.proxy`, a
    collision hull's proxy) was made from, or None (not a result, or its source is gone or no
    longer a mesh). A result parented to a mesh that is no result (a proxy follows its source)
    has that parent as its source, which stays right after the user renamed the source; else
    the object named by `skelform_source`."""
    if ob is None or not ob.get("skelform_result"):
        return None
    parent = ob.parent
    if parent is not None and parent.type == "MESH" and not parent.get("skelform_result"):
        return parent
    name = ob.get("skelform_source")
    source = bpy.data.objects.get(name) if isinstance(name, str) else None
    if source is None or source.type != "MESH" or source.get("skelform_result"):
        return None
    return source


def source_meshes(context):
    """The mesh objects to work on, by name: the selected meshes that are not Skelform results,
    and the source of every selected result, so that with a `.parts` copy or a proxy selected
    (what an operator leaves selected, its source hidden) the user can still act on its source
    (docs/blender.md, "Results and their sources")."""
    found = {}
    for ob in context.selected_objects:
        source = result_source(ob) if ob.get("skelform_result") else (ob if ob.type == "MESH" else None)
        if source is not None:
            found[source.name] = source
    return [found[name] for name in sorted(found)]


def hidden_active_message(context):
    """The reason when the active object is hidden (clicked in the Outliner while its eye is
    closed: active, but a hidden object cannot be selected), else None."""
    view_layer = getattr(context, "view_layer", None)
    ob = view_layer.objects.active if view_layer is not None else None
    if ob is None or ob.visible_get(view_layer=view_layer):
        return None
    return (f"'{ob.name}' is hidden, so it cannot be selected: show it (the eye in the Outliner, or "
            f"Proxy Objects > Sources) and select it")


def no_source_message(context):
    """Why source_meshes(context) is empty, in words."""
    for ob in context.selected_objects:
        if ob.get("skelform_result"):
            return f"'{ob.name}' is a Skelform result whose source '{ob.get('skelform_source', '?')}' is gone"
    return hidden_active_message(context) or "Select one or more mesh objects"


def results_of(context, source):
    """Skelform results in the view layer that were made from `source`."""
    return [ob for ob in context.view_layer.objects
            if ob.get("skelform_result") and ob.get("skelform_source") == source.name]


# Sources that a running background job works on (name -> job label): a second run on the same
# object while one is running (a double click on the button) is refused (ModalJobMixin.busy).
_RUNNING = {}


def remove_object(ob, materials=False):
    """Delete `ob`, then its mesh or armature once nothing else uses it, so a re-run that replaces
    a result leaves no orphan data; materials=True: its materials too once unused (a sketch
    part's material is its own, a proxy's or parts object's are shared)."""
    data = ob.data
    mats = list(data.materials) if materials and ob.type == "MESH" else []
    bpy.data.objects.remove(ob)
    if data is not None and data.users == 0:
        if isinstance(data, bpy.types.Mesh):
            bpy.data.meshes.remove(data)
        elif isinstance(data, bpy.types.Armature):
            bpy.data.armatures.remove(data)
    for m in mats:
        if m is not None and m.users == 0:
            bpy.data.materials.remove(m)


def link_like(new_ob, source):
    """Link `new_ob` into the collections of `source` (the scene collection if it has none)."""
    collections = list(source.users_collection) or [bpy.context.scene.collection]
    for coll in collections:
        coll.objects.link(new_ob)


def poll_objects(cls, context, targets, missing_message, needs_native=True):
    """Operator poll: the compiled module (unless not needs_native), Object Mode and something to
    work on (targets(context) not empty); otherwise False with the reason as the poll message."""
    problem = native_problem() if needs_native else None
    if problem is not None:
        cls.poll_message_set(problem.splitlines()[0])
        return False
    if context.mode != "OBJECT":
        cls.poll_message_set("Switch to Object Mode")
        return False
    if not targets(context):
        cls.poll_message_set(missing_message(context) if callable(missing_message) else missing_message)
        return False
    return True


# Properties shown by an operator and by the panel settings it takes its defaults from.

def resolution_property():
    return IntProperty(name="Resolution", description="Voxels along the longest side of each mesh",
                       default=80, min=RESOLUTION_MIN, max=RESOLUTION_MAX)


def budget_property(description="Number of d-cylinders", **extra):
    return IntProperty(name="Budget", description=description, default=20, min=1, max=BUDGET_MAX, **extra)


def weights_property(**extra):
    return FloatVectorProperty(name="Weights", description="How much the fit cares about the proxy's surface, "
                               "the location of its centre line and its volume (only their ratios count)",
                               size=3, default=(1 / 3, 1 / 3, 1 / 3), min=0.0, max=1.0, **extra)


# The three weights of the distortion E = w1*psi1 + w2*psi2 + w3*psi3 (dissertation Eq. 3.5,
# docs/thumbnails.md "Fit"): surface distance, centre-line location, volume.
WEIGHT_LABELS = ("Surface", "Location", "Volume")


def normalised_weights(values):
    """The weights as the fit uses them (sum 1), or None when they are all zero."""
    values = [max(0.0, float(v)) for v in values]
    total = sum(values)
    return None if total <= 0 else [v / total for v in values]


def draw_weights(layout, data, prop="weights"):
    """The three weights, labelled, and the normalised shares the fit uses."""
    col = layout.column(align=True)
    col.label(text="Fit Weights")
    for i, label in enumerate(WEIGHT_LABELS):
        col.prop(data, prop, index=i, text=label)
    shares = normalised_weights(getattr(data, prop))
    if shares is None:
        layout.label(text="All weights are 0: raise one", icon="ERROR")
    else:
        layout.label(text="Used as " + " / ".join(f"{round(100 * w)} %" for w in shares))


def wrapped_labels(layout, context, text, icon="NONE", first_icon_only=True):
    """`text` as labels wrapped to the width of the region (the sidebar is ~200 px wide by
    default and cuts off long labels)."""
    import textwrap

    region = getattr(context, "region", None)
    width = getattr(region, "width", 0) or 220
    scale = getattr(getattr(context, "preferences", None), "system", None)
    ui = getattr(scale, "ui_scale", 1.0) or 1.0
    # ~6.9 px a character of the UI font at scale 1; the region's width includes the tab
    # column, the panel and box margins and the icon (~70 px; measured on screenshots of the
    # default sidebar).
    chars = max(16, int((width - 70) / (6.9 * ui)))
    col = layout.column(align=True)
    first = True
    for paragraph in str(text).splitlines() or [""]:
        for line in textwrap.wrap(paragraph, chars) or [""]:
            col.label(text=line, icon=icon if (first or not first_icon_only) else "BLANK1")
            first = False
    return col


class ModalJobMixin:
    """One long operator run over several source objects, interactive: prepare each source on
    the main thread, run the native work for all of them on a worker thread, poll it every
    TIMER_INTERVAL_S, show "<job_label>: <words> <percent> %  (Esc to cancel)" in the status bar
    (one percent over the whole run that only grows, stages in user words: core.progress_words),
    and build the results on the main thread when it is done.

    Items are tuples whose first two entries are the source object and its name. The operator
    provides ``job_items_done(context, items, results)`` (returns the operator's result set;
    a result is the item's value or the exception that item raised) and may override
    ``job_discard(items)`` (the whole job failed or was cancelled: free what prepare made).
    """

    job_label = "Skelform"
    # The pipeline stages this job runs (core.progress_words), for one growing percent.
    job_stages = None

    def busy(self, sources):
        """Report and return True when a background job already works on one of `sources`
        (the button pressed twice): a second job would build the same result twice."""
        running = [s.name for s in sources if s.name in _RUNNING]
        if not running:
            return False
        names = ", ".join(f"'{n}'" for n in running)
        self.report({"WARNING"}, f"{names} {'is' if len(running) == 1 else 'are'} already being processed "
                                 f"({_RUNNING[running[0]]}, see the status bar): wait for it, or press Esc to stop it")
        return True

    def prepare_items(self, sources, prepare):
        """Main thread: prepare(source) -> item for every source (the interactive path's
        preparation, or the synchronous path's whole work); a failure is reported and
        remembered in self._failed, the other sources go on."""
        self._failed, items = [], []
        for source in sources:
            try:
                items.append(prepare(source))
            except Exception as e:  # core errors carry actionable messages
                self._failed.append(source.name)
                self.report({"ERROR"}, f"{source.name}: {e}")
        return items

    def start_job(self, context, items, work_one):
        """Start work_one(item, progress, cancel) for every item on a worker thread. work_one must
        not touch bpy (nor self): pass it plain values. An item that fails gets its exception as
        its result and the others go on; cancelling stops them all."""
        from .. import jobs
        from ..core import progress_words

        def work(_progress, cancel):
            results = []
            for i, item in enumerate(items):
                try:
                    results.append(work_one(item, run.item(i), cancel))
                except Exception as e:
                    if cancel.is_cancelled:
                        raise
                    results.append(e)  # this object failed; the others go on
            return results

        self._job_items = items
        self._job = jobs.BackgroundJob(work)
        run = progress_words.RunProgress([item[1] for item in items],
                                         self.job_stages or progress_words.DECOMPOSE_STAGES, self._job.report)
        self._job.report(run.first_words(), 0.0)  # the first stage's words from the start, not "starting"
        self._running = [item[1] for item in items]
        for name in self._running:
            _RUNNING[name] = self.job_label
        self._job.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(TIMER_INTERVAL_S, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._job.cancel()
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        from ..core.progress_words import status_text

        done, words, fraction = self._job.poll()
        context.window_manager.progress_update(int(100 * fraction))
        if context.workspace is not None:
            context.workspace.status_text_set(status_text(self.job_label, words, fraction))
        if not done:
            return {"RUNNING_MODAL"}
        self.end_job(context)
        if self._job.error is not None:
            self.say_notes()
            self.job_discard(self._job_items)
            if self._job.cancelled:
                self.report({"WARNING"}, "Skelform: cancelled")
            else:
                self.report({"ERROR"}, f"Skelform: {self._job.error}")
            return {"CANCELLED"}
        return self.job_items_done(context, self._job_items, self._job.result)

    def cancel(self, context):
        """Blender ends the modal run itself (a file loaded, the window closed): stop the job
        and free what it prepared."""
        self._job.cancel()
        self._job.wait(30)
        self.end_job(context)
        self.job_discard(self._job_items)

    def end_job(self, context):
        for name in getattr(self, "_running", ()):
            _RUNNING.pop(name, None)
        self._running = []
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def job_discard(self, items):
        """The job failed or was cancelled as a whole; nothing to free by default."""

    def take_notes(self):
        """The warnings noted while preparing (warn_open_surface), once."""
        notes = list(getattr(self, "_notes", ()))
        self._notes = []
        return notes

    def say_notes(self):
        for note in self.take_notes():
            self.report({"WARNING"}, note)

    def build_each(self, items, results, build, on_error=None):
        """Main thread: build(item, result) for every item whose work succeeded and whose source
        still exists; failures are reported (on_error(item) frees what the item holds)."""
        finished = []
        for item, result in zip(items, results):
            source, name = item[0], item[1]
            try:
                source.name  # the user may have deleted it meanwhile (ReferenceError)
                if isinstance(result, Exception):
                    raise result
                finished.append(build(item, result))
            except Exception as e:
                if on_error is not None:
                    on_error(item)
                self._failed.append(name)
                self.report({"ERROR"}, f"{name}: {e}")
        return finished

    def show_results(self, context, done, failed, summary):
        """Show the new objects (done: tuples (source, new object, ...)), select them, make the
        last one active, and hide each source and its other Skelform results, so what the user
        sees is the result and not the unchanged model it lies on (hide_set: the view layer's
        eye, undoable; nothing is deleted). Reports `summary` and says what was hidden and how
        to show it (docs/blender.md, "Results and their sources")."""
        if not done:
            self.say_notes()
            return {"CANCELLED"}
        for ob in context.selected_objects:
            ob.select_set(False)
        hidden = []
        for entry in done:
            source = entry[0]
            new = {ob.name for ob in entry[1:] if isinstance(ob, bpy.types.Object)}
            for ob in [source] + results_of(context, source):
                if ob.name in new or ob.hide_get():
                    continue
                ob.hide_set(True)
                if ob.parent is None or ob.parent.name not in hidden:
                    hidden.append(ob.name)  # a child hidden with its parent is not named
        for entry in done:
            for ob in entry[1:]:
                if isinstance(ob, bpy.types.Object):
                    ob.hide_set(False)
            entry[1].select_set(True)
        context.view_layer.objects.active = done[-1][1]
        redraw_areas(context)
        if hidden:
            names = ", ".join(f"'{n}'" for n in hidden[:3])
            if len(hidden) > 3:
                names += f" and {len(hidden) - 3} more"
            them = "it" if len(hidden) == 1 else "them"
            summary += f"; {names} hidden (Alt+H or the eye in the Outliner shows {them})"
        notes = self.take_notes()
        # One line: the status bar shows the last report only.
        summary = ". ".join([summary] + notes)
        self.report({"WARNING"} if failed or notes else {"INFO"}, summary)
        return {"FINISHED"}


def redraw_areas(context):
    """Redraw every area of the window, so the sidebar shows a result made from a timer or a
    property update at once, not at the next mouse move."""
    screen = getattr(context, "screen", None)
    for area in getattr(screen, "areas", ()):
        area.tag_redraw()


def warn_open_surface(op, name, mesh):
    """Note a source that is not a closed surface (core.wording); the run goes on. The note is
    said with the run's last report (ModalJobMixin.say_notes): a report made while the job runs
    is hidden by the status bar's progress and then replaced by the result line."""
    from ..core import wording

    message = wording.open_surface_warning(name, wording.open_edge_count(mesh.vertices, mesh.face_offsets,
                                                                          mesh.face_indices))
    if message is not None:
        if not hasattr(op, "_notes"):
            op._notes = []
        op._notes.append(message)


def take_panel_settings(op, context, names):
    """Operator invoked from the UI: the panel's values (Scene.skelform.proxy) for the given
    property names, unless the caller set them."""
    scene_settings = getattr(context.scene, "skelform", None)
    settings = getattr(scene_settings, "proxy", None)
    if settings is None:
        return
    for name in names:
        if not op.properties.is_property_set(name):
            setattr(op, name, getattr(settings, name))
