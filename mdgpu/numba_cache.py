"""numba's on-disk cache, made self-healing.

numba reads a cache entry (index ``.nbi``, data ``.nbc`` in ``__pycache__`` or
``NUMBA_CACHE_DIR``) before compiling; an entry left truncated or garbled (a full disk, a
killed process, a copied tree) makes that read raise, in every later process, until someone
deletes the files by hand. :func:`install` wraps the one method every numba dispatcher (CPU
and CUDA) loads through: an unreadable entry is deleted, one WARNING line says so, and numba
compiles the kernel and writes a fresh entry, as it does when there is no cache at all.
"""
from __future__ import annotations

import os
import sys

_installed = False
_warned: set = set()


def _discard(cache, exc) -> None:
    cache_file = getattr(cache, "_cache_file", None)
    index = getattr(cache_file, "_index_path", None)
    if index is None:
        return
    folder = os.path.dirname(index)
    stem = os.path.basename(index)[:-len(".nbi")]
    try:
        names = os.listdir(folder)
    except OSError:
        names = []
    for name in names:
        # the index and its numbered data files: STEM.nbi, STEM.N.nbc
        if name == stem + ".nbi" or (name.startswith(stem + ".") and name.endswith(".nbc")):
            try:
                os.unlink(os.path.join(folder, name))
            except OSError:
                pass
    if index not in _warned:
        _warned.add(index)
        reason = str(exc).splitlines()[0] if str(exc) else ""
        sys.stderr.write(f"WARNING: numba cache entry {index} was unreadable ({type(exc).__name__}: {reason}); "
                         "discarded, the kernel is compiled again\n")


def install() -> None:
    """Wrap numba's Cache.load_overload once per process (idempotent)."""
    global _installed
    if _installed:
        return
    from numba.core import caching
    original = caching.Cache.load_overload

    def load_overload(self, sig, target_context):
        try:
            return original(self, sig, target_context)
        except Exception as exc:  # an unreadable entry: a miss, after removing it
            _discard(self, exc)
            return None

    load_overload.__wrapped__ = original
    caching.Cache.load_overload = load_overload
    _installed = True
