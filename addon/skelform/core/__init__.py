"""The bpy-free core of the add-on: mesh data, user-facing errors, the decompose -> measure ->
fit pipeline, the skeleton document, atomic file writes, number formatting and the part palette.

Nothing here imports bpy; the batch command (``skelform.batch``) and the Blender layer
(``skelform.blender``) both build on it.
"""
