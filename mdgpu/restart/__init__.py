"""Restart files: mdgpu's own format (versioned; LAMMPS's binary format is not read or written).

Layout (format ``mdgpu-restart``, version 1): a zip archive, members stored uncompressed,
``header.json`` (JSON) plus ``arrays/NAME.npy`` (numpy .npy, no pickles); see
:mod:`mdgpu.restart.fileformat`. Header keys:

- ``format``, ``version``, ``mdgpu`` (the writer's version); ``step``, ``atime``,
  ``atimestep`` (elapsed time as LAMMPS keeps it), ``dt``, ``units``, ``dimension``
- ``box``: ``boundary`` (per dimension the lo/hi styles p|f|s|m), ``dimension``; arrays
  ``box_lo``, ``box_hi``, ``box_pad``, ``box_min_lo``, ``box_min_hi`` (distance units)
- ``natoms``, ``ntypes``; arrays ``x v f`` (N x 3 float64), ``image`` (N x 3 int32),
  ``types`` (int32), ``ids`` (int64), ``mask`` (int32): STORAGE order, not id order;
  ``mass``, ``mass_set`` (per type, index 0 unused)
- ``groups`` ({name: mask bit index}); ``pair`` ({style, state}: the pair style's
  ``state_dict``, coefficients as arrays)
- ``neighbor`` (skin, every, delay, check), ``sort_every``, ``next_sort`` (step of the next
  spatial sort), ``ago`` (steps since the last neighbour build; null before the first run),
  array ``xhold`` (positions at that build, storage order; host backends only),
  ``forces_valid`` (f holds the last step's forces), ``backend`` (name, precision, threads)
- ``thermo`` (every, keywords, norm, lost), ``reporter`` and ``order_tracker`` ({kind,
  state}: LAMMPS's storage order for the random streams), ``computes`` (IDs only: not saved)
- ``fixes``: per fix ``id``, ``style``, ``group``, ``bit``, ``restart_global`` and ``state``
  (every attribute, Values and arrays as arrays) or null with ``why`` (an attribute a file
  cannot hold, e.g. an open file)

Encoded values (:mod:`mdgpu.restart.codec`): ``{"__array__": NAME}``, ``{"__values__":
NAME}``, ``{"__tuple__": [...]}``, ``{"__dict__": [[k, v], ...]}``.

Two ways back:

- Python, bitwise: ``sim.save(path)`` and ``Simulation.load(path, backend=...)`` restore
  everything, fixes included (thermostat chains, RanMars states), and the next ``run(M)``
  continues bit for bit as the uninterrupted run would have (cpu and reference backends, same
  thread count; see :mod:`mdgpu.restart.resume`). A thermostat ramp must be given the original
  run's start/stop (``run(M, start=0, stop=N+M)``), as in LAMMPS.
- Scripts, LAMMPS's rules: ``read_restart`` restores units, dimension, timestep, step, box,
  atoms, groups, masses, pair style and coefficients; fixes, computes, neighbour settings,
  thermo and dumps are re-specified by the script. A re-specified fix with the same ID and
  style whose class has ``restart_global`` (fix nvt: its chain) takes the saved state; with
  the same settings it continues exactly. Other fixes start afresh: fix langevin re-seeds
  from its command, so its continuation is statistically, not bitwise, the same. Forces are
  recomputed at the set-up (as LAMMPS), so nve continues bitwise when the restart step was a
  thermo step of the original run (the kernels with and without energy may differ in the last
  bit, fastmath).
"""
from __future__ import annotations

from . import fileformat
from .fileformat import FORMAT, VERSION
from .resume import Resume
from .snapshot import KINDS, register

__all__ = ["save", "load", "read", "write", "Resume", "register", "KINDS", "FORMAT", "VERSION"]


def write(sim, path) -> None:
    """Write the simulation's restart file (atomically: temporary file + rename)."""
    from .snapshot import capture
    header, arrays = capture(sim)
    fileformat.write(path, header, arrays)


save = write


def read(path):
    """(header, arrays) of a restart file (MdgpuError for a file that is not ours or newer)."""
    return fileformat.read(path)


def load(path, sim_class, backend="auto", precision="double", threads=None, output=None, reporter=None):
    """A ``sim_class`` (Simulation) continuing from the file exactly, fixes included (see the
    module doc); ``Simulation.load`` is the public entry (the class is passed in so that this
    package never imports the engine's run loop, which imports it)."""
    import dataclasses
    from .. import styles
    from ..backends import make_backend
    from ..errors import MdgpuError
    from . import snapshot
    header, arrays = read(path)
    styles.load("pair")
    styles.load("fix")
    state = snapshot.build_state(header, arrays)
    pair = snapshot.build_pair(header, arrays)
    fixes = []
    for entry in header["fixes"]:
        if entry["state"] is None:
            raise MdgpuError(f"fix {entry['id']} {entry['style']} was not saved in {path} ({entry['why']}); "
                             "re-specify it after read_restart")
        fixes.append(snapshot.build_fix(entry, arrays))
    if reporter is None and header["reporter"] in KINDS["reporter"]:
        reporter = KINDS["reporter"][header["reporter"]]()
    tracker_cls = KINDS["order_tracker"].get(header["order_tracker"]["kind"])
    sim = sim_class(state, make_backend(backend, precision, threads), pair=pair, output=output,
                     reporter=reporter, order_tracker=tracker_cls() if tracker_cls else None)
    snapshot.apply_settings(sim, header, arrays, state, pair)
    snapshot.restore_tracker(sim, header, arrays)
    sim.neighbor = dataclasses.replace(sim.neighbor, **header["neighbor"])
    th = dict(header["thermo"])
    th["keywords"] = tuple(th["keywords"])
    sim.thermo_settings = dataclasses.replace(sim.thermo_settings, **th)
    sim.fixes = fixes
    sim.resume = Resume(header, arrays, exact_fixes=fixes, forces=True)
    return sim
