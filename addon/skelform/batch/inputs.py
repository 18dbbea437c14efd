"""Input discovery and model names (bpy-free)."""

import dataclasses
import os

# Read by the native reader so faces come in the file's order exactly.
NATIVE_EXTENSIONS = (".off", ".obj")
# Read through Blender's importers (the ones Blender 3.4 has; docs/blender.md).
BLENDER_EXTENSIONS = (".stl", ".ply", ".fbx", ".glb", ".gltf", ".x3d", ".wrl", ".dae")
ALL_EXTENSIONS = NATIVE_EXTENSIONS + BLENDER_EXTENSIONS


@dataclasses.dataclass
class ModelInput:
    path: str   # absolute
    name: str   # output sub-folder and report name; the stem, made unique within the run


def discover_inputs(paths):
    """Files named explicitly (any extension: an unsupported one is reported as that model's
    error) and supported files under folders, recursively, sorted. Returns (models, missing):
    missing = paths that do not exist (reported as failed models too)."""
    files, missing = [], []
    for p in paths:
        if os.path.isdir(p):
            found = []
            for root, dirs, names in os.walk(p):
                dirs.sort()
                for n in names:
                    if os.path.splitext(n)[1].lower() in ALL_EXTENSIONS:
                        found.append(os.path.join(root, n))
            files.extend(sorted(found))
        elif os.path.exists(p):
            files.append(p)
        else:
            missing.append(p)
    seen, unique = set(), []
    for f in files:
        a = os.path.abspath(f)
        if a not in seen:
            seen.add(a)
            unique.append(a)
    return assign_names(unique), missing


def assign_names(paths):
    """Stem of each file; a later file whose stem (case-insensitively) is taken gets
    <stem>-<ext> (a.obj, a.off -> a, a-off), then -2, -3... Deterministic for a given input list."""
    used, models = set(), []
    for p in paths:
        stem, ext = os.path.splitext(os.path.basename(p))
        stem = stem or "model"
        name, k = stem, 2
        if name.lower() in used and ext:
            name = f"{stem}-{ext[1:]}"
        base = name
        while name.lower() in used:
            name = f"{base}-{k}"
            k += 1
        used.add(name.lower())
        models.append(ModelInput(path=p, name=name))
    return models
