"""The add-on's import structure: no module imports one that imports it back (directly or
through a chain, function-local imports included), and the bpy-free modules never load or even
try to import bpy."""

import ast
import json
import os
import subprocess

from conftest import ADDON_DIR

PYTHON = "/usr/bin/python3"  # the interpreter Blender 3.4 uses (and the module is built for)
PACKAGE_DIR = os.path.join(ADDON_DIR, "skelform")
# Modules that exist only inside Blender.
BLENDER_MODULES = ("bpy", "_bpy", "bmesh", "mathutils", "gpu", "bgl", "blf", "bpy_extras", "idprop", "aud")


def module_files(package_dir, package="skelform"):
    """{dotted module name: path} of every .py file under package_dir; compiled extension
    modules (``_native*.so``) are there too, with path None (they import nothing of ours)."""
    found = {}
    for root, dirs, files in os.walk(package_dir):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        rel = os.path.relpath(root, package_dir)
        parts = [package] + ([] if rel == "." else rel.split(os.sep))
        for f in sorted(files):
            if f.endswith(".so"):
                found[".".join(parts + [f.split(".")[0]])] = None
                continue
            if not f.endswith(".py"):
                continue
            name = ".".join(parts if f == "__init__.py" else parts + [f[:-3]])
            found[name] = os.path.join(root, f)
    return found


def imports_of(name, path, modules):
    """Modules of `modules` that `name` imports anywhere in its file (module level, functions,
    classes). `from P import x` counts as importing P.x when that is a module, else P."""
    is_package = os.path.basename(path) == "__init__.py"
    with open(path, encoding="utf-8") as f:
        tree = ast.parse(f.read(), filename=path)
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in modules:
                    out.add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_package else name.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in modules:
                    out.add(sub)
                elif target in modules:
                    out.add(target)
    out.discard(name)
    return out


def import_cycles(package_dir, package="skelform"):
    """Every strongly connected group of more than one module (Tarjan), as sorted name lists."""
    modules = module_files(package_dir, package)
    graph = {name: sorted(imports_of(name, path, modules)) if path else [] for name, path in modules.items()}
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                cycles.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles, graph


def test_no_import_cycles():
    cycles, graph = import_cycles(PACKAGE_DIR)
    assert len(graph) > 20  # the walk found the add-on
    described = ["; ".join(f"{m} -> {', '.join(w for w in graph[m] if w in group)}" for m in group)
                 for group in cycles]
    assert not cycles, "modules that import each other back:\n" + "\n".join(described)


def test_cycle_detector_sees_function_local_and_relative_imports(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("def f():\n    from .sub import c\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "c.py").write_text("from ..a import something\n")
    (pkg / "d.py").write_text("import pkg.a\n")
    cycles, graph = import_cycles(str(pkg), "pkg")
    assert cycles == [["pkg.a", "pkg.b", "pkg.sub.c"]]
    assert graph["pkg.d"] == ["pkg.a"]


def _bpy_free_modules():
    """Every module outside skelform.blender (and not a __main__ that would run the command)."""
    return [m for m, path in module_files(PACKAGE_DIR).items()
            if path and not m.startswith("skelform.blender") and not m.endswith("__main__")]


def test_bpy_free_modules_never_import_bpy():
    """In plain Python (no bpy installed), the public modules and every bpy-free module import,
    and none of them loads, or even tries to import, a Blender-only module: a meta-path hook
    records every attempt."""
    names = ["skelform", "skelform.api", "skelform.thumbnail", "skelform.batch"] + _bpy_free_modules()
    code = f"""
import importlib, importlib.abc, json, sys
BLENDER = {BLENDER_MODULES!r}
attempts = []

class Recorder(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLENDER:
            attempts.append(name)
        return None  # let the real finders decide (they find nothing in plain Python)

sys.meta_path.insert(0, Recorder())
for name in {names!r}:
    importlib.import_module(name)
print(json.dumps({{"attempts": attempts,
                   "loaded": sorted(m for m in sys.modules if m.split(".")[0] in BLENDER)}}))
"""
    env = dict(os.environ, PYTHONPATH=ADDON_DIR)
    p = subprocess.run([PYTHON, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    result = json.loads(p.stdout.strip().splitlines()[-1])
    assert result == {"attempts": [], "loaded": []}, result
