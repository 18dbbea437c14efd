"""User-facing errors of the add-on (bpy-free)."""


class BatchError(Exception):
    """A model could not be processed; the message is what the user sees (report.json in the
    batch command, the operator's report in Blender), so it says what to do."""
