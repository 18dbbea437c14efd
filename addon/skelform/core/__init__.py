"""bpy-free logic of the add-on (importable and tested in plain Python)."""
