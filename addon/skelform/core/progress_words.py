"""One overall progress for a long run, in words a user knows (bpy-free).

The compiled core reports ``progress(stage, fraction)`` with short internal stage names
("voxelize", "thin", "skeleton_graph", ...) and a fraction *within* that stage; some stages run
inside others (the refinement measures radii for its sub-branch test, and the graph builder
reports "skeleton_graph" inside "graph"), so read naively the stage names jump back and forth and
the percent falls from 90 % to 0 %. :class:`OverallProgress` turns that into what the status bar
shows: one percent in 0..100 that never decreases, and the words of the stage the run is in.

Stage order and weights (the share of the bar each stage gets) follow the pipeline of
docs/architecture.md ("Pipeline A"); the weights are the measured time shares of the sample
models at resolutions 80-200 (``api.decompose`` timings), rounded. They only shape the bar: a
wrong weight makes the bar move unevenly, never backwards.
"""

# (internal stage name, user words, weight). In pipeline order.
DECOMPOSE_STAGES = (
    ("validate", "Checking the mesh", 1),
    # The decomposition in the six orderings of the shape's axes (frame_votes), two at once, at
    # most at vote_resolution (128). Up to 128 the winner's result is kept and the stages below
    # do not run again; above it they run once at the full resolution and cost more than the
    # coarse votes. About the weight of the stages below, half the bar.
    ("orient", "Trying the shape's orientations", 80),
    ("voxelize", "Voxelizing", 8),
    ("thin", "Finding the skeleton", 12),
    ("graph", "Finding the skeleton", 2),
    ("refine", "Cleaning up the skeleton", 18),
    ("radii", "Measuring radii", 18),
    ("decompose", "Cutting into parts", 4),
    ("label", "Coloring the faces by part", 14),
)
PROXY_STAGES = DECOMPOSE_STAGES + (
    ("measure", "Measuring the parts", 20),
    ("fit", "Fitting cylinders", 3),
)

# Names that are another name's progress (reported inside it).
ALIASES = {"skeleton_graph": "graph"}
# Stages that report from inside another before that one has finished: while the outer stage
# has not reported 1.0, their reports are sub-steps of it and do not move the run on.
NESTED = {"refine": frozenset({"radii", "graph"})}


class OverallProgress:
    """Callable ``progress(stage, fraction)`` for the core; ``words`` and ``fraction`` (0..1,
    never decreasing) say where the whole run is. Unknown stage names keep the current words
    (and still never move the bar back)."""

    def __init__(self, stages=DECOMPOSE_STAGES):
        if not stages:
            raise ValueError("at least one stage")
        self._names = [s[0] for s in stages]
        self._words = [s[1] for s in stages]
        weights = [float(s[2]) for s in stages]
        if any(w <= 0 for w in weights):
            raise ValueError("stage weights must be positive")
        total = sum(weights)
        self._start, acc = [], 0.0
        for w in weights:
            self._start.append(acc / total)
            acc += w
        self._span = [w / total for w in weights]
        self._index = 0
        self._finished_current = False
        self.fraction = 0.0

    @property
    def words(self):
        return self._words[self._index]

    def __call__(self, stage, fraction):
        stage = ALIASES.get(str(stage), str(stage))
        f = min(1.0, max(0.0, float(fraction)))
        if stage not in self._names:
            return
        i = self._names.index(stage)
        current = self._names[self._index]
        if i > self._index:
            if not self._finished_current and stage in NESTED.get(current, ()):
                return  # a sub-step of the current stage
            self._index, self._finished_current = i, False
        elif i < self._index:
            return  # an earlier stage's report (from inside the current one): no step back
        if f >= 1.0:
            self._finished_current = True
        value = self._start[self._index] + self._span[self._index] * f
        self.fraction = max(self.fraction, min(1.0, value))


class RunProgress:
    """Several objects in one run: object ``index`` of ``count`` gets an equal share of the
    bar. ``report(words, fraction)`` receives the overall words and fraction after every
    update; the words name the object when there are several."""

    def __init__(self, names, stages, report):
        self._names = list(names)
        self._stages = stages
        self._report = report
        self._done = 0.0

    def item(self, index):
        """The core's progress callback for object `index`."""
        count = max(1, len(self._names))
        tracker = OverallProgress(self._stages)

        def progress(stage, fraction):
            tracker(stage, fraction)
            self._done = max(self._done, (index + tracker.fraction) / count)
            self._report(self.label(index, tracker.words), self._done)

        return progress

    def label(self, index, words):
        if len(self._names) > 1:
            return f"{words} '{self._names[index]}' ({index + 1}/{len(self._names)})"
        return words

    def first_words(self):
        return self.label(0, self._stages[0][1]) if self._names else self._stages[0][1]


def status_text(job_label, words, fraction):
    """The status-bar line of a running job: "<label>: <words> 42 %  (Esc to cancel)"."""
    percent = int(100 * min(1.0, max(0.0, float(fraction))))
    return f"{job_label}: {words} {percent} %  (Esc to cancel)"
