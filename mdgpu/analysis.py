"""MDAnalysis bridge: Universes from a run's kept frames or from its dump files.

MDAnalysis assumes Angstrom and picoseconds; mdgpu hands it LAMMPS ``lj`` numbers unchanged,
so inside these Universes a "length" is sigma and a "time" is tau. Analyses that only
compare, fit or integrate (InterRDF, EinsteinMSD, ...) are unit-agnostic and give lj-unit
results; anything that converts units (e.g. to g/cm^3) would be meaningless.
"""
from __future__ import annotations

import numpy as np


def _mda():
    from .errors import optional_import
    return optional_import("MDAnalysis", "analysis", "the MDAnalysis bridge")


def universe(sim, coordinates: str = "unwrapped"):
    """Universe over the frames ``sim.keep(every=N)`` recorded (``coordinates``: unwrapped
    for diffusion, wrapped for structure). Box dimensions and time per frame are set."""
    rec = getattr(sim, "recorder", None)
    if rec is None or not rec.steps:
        raise ValueError("no frames kept: call sim.keep(every=N) before sim.run()")
    mda = _mda()
    from MDAnalysis.coordinates.memory import MemoryReader
    n = len(rec.types)
    u = mda.Universe.empty(n, trajectory=False)
    u.add_TopologyAttr("types", [str(t) for t in rec.types])
    u.add_TopologyAttr("masses", rec.masses)
    u.add_TopologyAttr("ids", np.arange(1, n + 1))
    frames = np.asarray(rec.unwrapped if coordinates == "unwrapped" else rec.wrapped, dtype=np.float32)
    dims = np.array([[*b, 90.0, 90.0, 90.0] for b in rec.boxes], dtype=np.float32)
    times = rec.times
    dt = float(times[1] - times[0]) if len(rec.steps) > 1 else float(rec.dt)
    if len(times) > 2 and not np.allclose(np.diff(times), dt, rtol=1e-9, atol=0.0):
        raise ValueError("kept frames are not evenly spaced in time (the timestep or keep interval "
                         "changed between runs); call sim.keep(every=N) again after such a change")
    u.load_new(frames, format=MemoryReader, dimensions=dims, dt=dt)
    return u


def universe_from_dump(path: str, coordinates: str = "auto"):
    """Universe from a LAMMPS text dump (atom or custom style), read by MDAnalysis; time per
    frame is the step difference (lj: multiply by the timestep for tau)."""
    mda = _mda()
    conv = coordinates if coordinates != "auto" else "auto"
    return mda.Universe(path, format="LAMMPSDUMP", lammps_coordinate_convention=conv)


def universe_from_dcd(topology_data: str, dcd: str):
    """Universe from a DCD trajectory with a LAMMPS data file (write_data) as topology."""
    mda = _mda()
    return mda.Universe(topology_data, dcd, format="DCD", topology_format="DATA", atom_style="id type x y z")


def rdf(u, bins: int = 100, r_max: float = 4.0, types=None):
    """g(r) of ``u`` (types: a pair like ("1", "2") or None for all atoms); returns (r, g)."""
    from MDAnalysis.analysis.rdf import InterRDF
    if types is None:
        a = b = u.atoms
    else:
        a, b = u.select_atoms(f"type {types[0]}"), u.select_atoms(f"type {types[1]}")
    # Exclude self-pairs when both groups are the same atoms.
    r = InterRDF(a, b, nbins=bins, range=(0.0, r_max), exclusion_block=(1, 1) if a == b else None).run()
    return r.results.bins, r.results.rdf
