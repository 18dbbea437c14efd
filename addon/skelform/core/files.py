"""Atomic file writes, hashes and the .seg text (bpy-free)."""

import hashlib
import json
import os
import tempfile


def atomic_write_bytes(path, data):
    """Write to a temporary file in the same folder, then rename over path (atomic on POSIX):
    readers never see a half-written file, an interrupted run leaves the old file or none."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp creates 0600; outputs get the usual mode
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write_text(path, text):
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path, obj, indent=None):
    text = json.dumps(obj, indent=indent, separators=(",", ":") if indent is None else (",", ": "),
                      allow_nan=False)
    atomic_write_text(path, text + "\n")


def seg_text(face_labels):
    """Princeton Segmentation Benchmark .seg text: one integer per face, one per line, in face order."""
    import numpy as np

    return "".join("%d\n" % int(v) for v in np.asarray(face_labels).reshape(-1))


def file_sha256(path, chunk=1 << 20):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while True:
            b = f.read(chunk)
            if not b:
                break
            h.update(b)
    return h.hexdigest()
