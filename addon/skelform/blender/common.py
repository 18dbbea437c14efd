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


def source_meshes(context):
    """Selected mesh objects that are not Skelform results (parts copies, skeletons, proxies), by name."""
    return sorted((ob for ob in context.selected_objects if ob.type == "MESH" and not ob.get("skelform_result")),
                  key=lambda o: o.name)


def link_like(new_ob, source):
    """Link `new_ob` into the collections of `source` (the scene collection if it has none)."""
    collections = list(source.users_collection) or [bpy.context.scene.collection]
    for coll in collections:
        coll.objects.link(new_ob)


def poll_objects(cls, context, targets, missing_message):
    """Operator poll: the compiled module, Object Mode and something to work on (targets(context)
    not empty); otherwise False with the reason as the poll message."""
    problem = native_problem()
    if problem is not None:
        cls.poll_message_set(problem.splitlines()[0])
        return False
    if context.mode != "OBJECT":
        cls.poll_message_set("Switch to Object Mode")
        return False
    if not targets(context):
        cls.poll_message_set(missing_message)
        return False
    return True


# Properties shown by an operator and by the panel settings it takes its defaults from.

def resolution_property():
    return IntProperty(name="Resolution", description="Voxels along the longest side of each mesh",
                       default=80, min=RESOLUTION_MIN, max=RESOLUTION_MAX)


def budget_property(description="Number of d-cylinders", **extra):
    return IntProperty(name="Budget", description=description, default=20, min=1, max=BUDGET_MAX, **extra)


def weights_property():
    return FloatVectorProperty(name="Weights", description="Distortion weights w1 (surface), w2 (location), "
                               "w3 (volume) of Eq. 3.5", size=3, default=(1 / 3, 1 / 3, 1 / 3), min=0.0, max=1.0)


class ModalJobMixin:
    """One long operator run over several source objects, interactive: prepare each source on
    the main thread, run the native work for all of them on a worker thread, poll it every
    TIMER_INTERVAL_S, show "<job_label>: <stage> <percent>  (Esc to cancel)" in the status bar,
    and build the results on the main thread when it is done.

    Items are tuples whose first two entries are the source object and its name. The operator
    provides ``job_items_done(context, items, results)`` (returns the operator's result set;
    a result is the item's value or the exception that item raised) and may override
    ``job_discard(items)`` (the whole job failed or was cancelled: free what prepare made).
    """

    job_label = "Skelform"

    def prepare_items(self, sources, prepare):
        """Main thread: prepare(source) -> item for every source; a failure is reported and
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

        def work(progress, cancel):
            results = []
            for i, item in enumerate(items):
                try:
                    results.append(work_one(item, jobs.sequence_progress(progress, i, len(items)), cancel))
                except Exception as e:
                    if cancel.is_cancelled:
                        raise
                    results.append(e)  # this object failed; the others go on
            return results

        self._job_items = items
        self._job = jobs.BackgroundJob(work).start()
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
        done, stage, fraction = self._job.poll()
        context.window_manager.progress_update(int(100 * fraction))
        if context.workspace is not None:
            context.workspace.status_text_set(
                f"{self.job_label}: {stage or 'starting'} {fraction:.0%}  (Esc to cancel)")
        if not done:
            return {"RUNNING_MODAL"}
        self.end_job(context)
        if self._job.error is not None:
            self.job_discard(self._job_items)
            if self._job.cancelled:
                self.report({"WARNING"}, "Skelform: cancelled")
            else:
                self.report({"ERROR"}, f"Skelform: {self._job.error}")
            return {"CANCELLED"}
        return self.job_items_done(context, self._job_items, self._job.result)

    def end_job(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def job_discard(self, items):
        """The job failed or was cancelled as a whole; nothing to free by default."""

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

    def select_results(self, context, done, failed, summary):
        """Select the new objects (done: tuples (source, new object, ...)) instead of their
        sources, make the last one active and report `summary`."""
        if not done:
            return {"CANCELLED"}
        for entry in done:
            entry[0].select_set(False)
            entry[1].select_set(True)
        context.view_layer.objects.active = done[-1][1]
        self.report({"WARNING"} if failed else {"INFO"}, summary)
        return {"FINISHED"}


def take_panel_settings(op, context, names):
    """Operator invoked from the UI: the panel's values (Scene.skelform_proxy) for the given
    property names, unless the caller set them."""
    settings = getattr(context.scene, "skelform_proxy", None)
    if settings is None:
        return
    for name in names:
        if not op.properties.is_property_set(name):
            setattr(op, name, getattr(settings, name))
