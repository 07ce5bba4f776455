"""The restart file on disk: one zip archive (no compression) holding

- ``header.json``: UTF-8 JSON, first member. ``{"format": "mdgpu-restart", "version": 1, ...}``;
  the other keys are described in :mod:`mdgpu.restart` (the package docstring).
- ``arrays/NAME.npy``: one numpy ``.npy`` file (format 1.0+, no pickles) per array the header
  refers to as ``{"__array__": "NAME"}``.

Written atomically: the archive goes to a temporary file in the target's directory, is
flushed and fsynced, and then renamed over the target (``os.replace``), so a reader sees the
old file or the complete new one, never a partial one, whatever happens during the write.
"""
from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile

import numpy as np

from ..errors import MdgpuError

FORMAT = "mdgpu-restart"
VERSION = 1
HEADER = "header.json"


def write(path: str, header: dict, arrays: dict) -> None:
    """Write ``header`` (JSON-able) and ``arrays`` ({name: ndarray}) to ``path`` atomically."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    head = dict(header, format=FORMAT, version=VERSION)
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise MdgpuError(f"cannot write restart file {path}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
                zf.writestr(HEADER, json.dumps(head, indent=1, sort_keys=True))
                for name, arr in arrays.items():
                    buf = io.BytesIO()
                    np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
                    zf.writestr(f"arrays/{name}.npy", buf.getvalue())
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise MdgpuError(f"cannot write restart file {path}: {exc.strerror or exc}") from None
        raise


def read(path: str) -> tuple[dict, dict]:
    """(header, {name: ndarray}) of a restart file; one-line MdgpuErrors for files that are
    missing, not ours, or of a newer version."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise MdgpuError(f"cannot open restart file {path}: No such file or directory")
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError):
        raise MdgpuError(f"{path} is not an mdgpu restart file") from None
    with zf:
        try:
            header = json.loads(zf.read(HEADER).decode("utf-8"))
        except (KeyError, ValueError, UnicodeDecodeError):
            raise MdgpuError(f"{path} is not an mdgpu restart file") from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise MdgpuError(f"{path} is not an mdgpu restart file")
        version = header.get("version")
        if not isinstance(version, int) or version > VERSION:
            raise MdgpuError(f"restart file {path} has format version {version}; this mdgpu reads "
                             f"versions up to {VERSION}")
        arrays = {}
        for info in zf.infolist():
            name = info.filename
            if name.startswith("arrays/") and name.endswith(".npy"):
                try:
                    arrays[name[7:-4]] = np.lib.format.read_array(io.BytesIO(zf.read(name)), allow_pickle=False)
                except (ValueError, zipfile.BadZipFile) as exc:
                    raise MdgpuError(f"restart file {path} is damaged ({name}: {exc})") from None
    return header, arrays
