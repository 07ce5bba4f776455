"""What a restart file holds, taken from a Simulation and put back into one.

``capture`` reads everything between two steps (the host copy of a device state), so it
can run at the end of any step of a run as well as between runs.
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np

from .. import styles
from ..errors import MdgpuError
from ..state import Box, State
from ..units import UNITS
from . import codec

PER_ATOM = ("x", "v", "f", "image", "types", "ids", "mask")
BOX_ARRAYS = ("lo", "hi", "pad", "min_lo", "min_hi")

# Front-end classes (reporters, storage-order trackers) by the name the file records; the
# LAMMPS layer registers its own, the engine only knows the base ones.
def _base_kinds():
    from ..reporting import OrderTracker, Reporter
    return {"reporter": {"base": Reporter}, "order_tracker": {"base": OrderTracker}}


KINDS: dict = _base_kinds()


def register(kind: str, name: str, cls) -> None:
    """Record ``cls`` as the class a restart file calls ``name`` (kind reporter|order_tracker)."""
    KINDS[kind][name] = cls


def kind_name(kind, obj):
    for name, cls in KINDS[kind].items():
        if type(obj) is cls:
            return name
    return None


def _neighbor_positions(sim):
    """Positions at the last neighbour build, storage order, where the backend keeps them on
    the host (cpu, reference); None on device backends or before the first run."""
    be, st = sim.backend, sim.state
    if not hasattr(sim, "_ago") or be.decides_rebuild_on_device or be.handles_domain:
        return None
    xh = getattr(be, "xhold", None)
    if not isinstance(xh, np.ndarray) or xh.shape != st.x.shape:
        return None
    return np.array(xh, dtype=np.float64)


def _fix_entry(fix, arrays, k):
    entry = {"id": fix.id, "style": fix.style, "group": fix.group, "bit": int(fix.bit),
             "restart_global": bool(getattr(fix, "restart_global", False)), "state": None}
    try:
        entry["state"] = codec.encode_attributes(fix, arrays, f"fix{k}_")
    except codec.Unencodable as exc:
        entry["why"] = str(exc)
        for name in [n for n in arrays if n.startswith(f"fix{k}_")]:
            del arrays[name]
    return entry


def capture(sim) -> tuple[dict, dict]:
    """(header, arrays) of the simulation now (see mdgpu.restart for the keys)."""
    # The package's version without importing the package (mdgpu imports the front ends).
    version = getattr(sys.modules.get("mdgpu"), "__version__", None)
    st, be = sim.state, sim.backend
    if st is None:
        raise MdgpuError("the simulation box is not defined yet (nothing to write)")
    be.sync_to_host(st)
    arrays = {f"box_{name}": np.asarray(getattr(st.box, name), dtype=np.float64) for name in BOX_ARRAYS}
    arrays.update({name: getattr(st, name) for name in PER_ATOM})
    arrays["mass"], arrays["mass_set"] = st.mass, st.mass_set
    ran = hasattr(sim, "_ago")
    xhold = _neighbor_positions(sim)
    if xhold is not None:
        arrays["xhold"] = xhold
    pair = None
    if sim.pair is not None:
        pair = {"style": sim.pair.style,
                "state": codec.Encoder(arrays, "pair_")({k: v for k, v in sim.pair.state_dict().items()})}
    tracker = sim.order_tracker
    thermo = dataclasses.asdict(sim.thermo_settings)
    thermo["keywords"] = list(thermo["keywords"])
    header = {
        "mdgpu": version,
        "step": int(sim.step), "atime": float(sim._atime), "atimestep": int(sim._atimestep), "dt": float(sim.dt),
        "units": sim.units.name, "dimension": int(sim.dimension),
        "box": {"boundary": [list(b) for b in st.box.boundary], "dimension": int(st.box.dimension),
                "tilt": [float(st.box.xy), float(st.box.xz), float(st.box.yz)], "triclinic": bool(st.box.triclinic)},
        "natoms": int(st.natoms), "ntypes": int(st.ntypes),
        "groups": dict(sim.groups.names),
        "pair": pair,
        "neighbor": dataclasses.asdict(sim.neighbor),
        "sort_every": int(sim.sort_every), "next_sort": int(sim._next_sort),
        "ago": int(sim._ago) if ran else None,
        "forces_valid": ran,
        "backend": {"name": be.name, "precision": be.precision, "threads": int(be.nthreads)},
        "thermo": thermo,
        "reporter": kind_name("reporter", sim.reporter),
        "order_tracker": {"kind": kind_name("order_tracker", tracker),
                          "state": codec.encode_attributes(tracker, arrays, "order_")},
        "fixes": [_fix_entry(f, arrays, k) for k, f in enumerate(sim.fixes)],
        "computes": list(sim.computes),
    }
    return header, arrays


def build_state(header, arrays) -> State:
    """The State the file holds (storage order as written)."""
    b = header["box"]
    box = Box(arrays["box_lo"].copy(), arrays["box_hi"].copy(), dimension=b["dimension"],
              boundary=tuple(tuple(f) for f in b["boundary"]), pad=arrays["box_pad"].copy(),
              min_lo=arrays["box_min_lo"].copy(), min_hi=arrays["box_min_hi"].copy())
    box.xy, box.xz, box.yz = b.get("tilt", (0.0, 0.0, 0.0))  # older files: orthogonal
    box.triclinic = bool(b.get("triclinic", False))
    per_atom = {name: np.ascontiguousarray(arrays[name]).copy() for name in PER_ATOM}
    return State(box=box, ntypes=header["ntypes"], mass=arrays["mass"].copy(),
                 mass_set=arrays["mass_set"].copy(), **per_atom)


def build_pair(header, arrays):
    entry = header["pair"]
    if entry is None:
        return None
    cls = styles.lookup("pair", entry["style"])
    if cls is None:
        raise MdgpuError(f"the restart file's pair style {entry['style']} is not known to this mdgpu")
    pair = cls()
    pair.load_state(codec.decode(entry["state"], arrays))
    return pair


def build_fix(entry, arrays):
    """The fix object of a file's fix entry, with its saved state (host Values)."""
    cls = styles.lookup("fix", entry["style"])
    if cls is None:
        raise MdgpuError(f"the restart file's fix style {entry['style']} is not known to this mdgpu")
    fix = cls.__new__(cls)
    vars(fix).update(codec.decode_attributes(entry["state"], arrays))
    return fix


def apply_settings(sim, header, arrays, state, pair):
    """What LAMMPS's read_restart restores: units, dimension, timestep and elapsed time, the
    step, atoms and box, groups, masses, pair style and coefficients, atom sort settings."""
    if header["units"] not in UNITS:
        raise MdgpuError(f"the restart file's units {header['units']} are not known to this mdgpu")
    sim.units = UNITS[header["units"]]
    sim.dimension = header["dimension"]
    sim.state = state
    sim.pair = pair
    sim.groups.names = dict(header["groups"])
    sim.step = header["step"]
    sim._dt = header["dt"]
    sim._atime, sim._atimestep = header["atime"], header["atimestep"]
    sim.sort_every = header["sort_every"]
    sim._next_sort = header["next_sort"]


def restore_tracker(sim, header, arrays):
    """The storage-order tracker's state, when the file's kind is the simulation's."""
    entry = header["order_tracker"]
    if entry["kind"] is not None and entry["kind"] == kind_name("order_tracker", sim.order_tracker):
        vars(sim.order_tracker).update(codec.decode_attributes(entry["state"], arrays))
