"""The first run after a restart file was read: ``Simulation.setup(resume=...)``.

A normal set-up sorts atom storage, rebuilds the neighbour list from the current positions,
recomputes forces and runs every fix's ``setup``; each of these changes the bits of the
continuation. Resuming instead

- keeps the storage order (no spatial sort),
- rebuilds the list from the positions of the last build (storage order, as saved), so the
  list, its ghosts and the pair summation order are the uninterrupted run's, and keeps the
  steps since that build (``ago``), so the next build comes on the same step,
- puts the saved forces back after the set-up evaluation (Python path: they carry what fixes
  added, e.g. langevin's random forces),
- continues fixes without their ``setup`` (their backend-resident values are uploaded).

It applies only while the state is the file's: same step, same atoms in the same storage
order at the same positions; anything that moved atoms in between (minimize, displace_atoms)
makes the set-up a normal one. Device backends keep their build schedule on the device: there
the list is rebuilt from the current positions (a valid continuation, not bitwise).
"""
from __future__ import annotations

import numpy as np

from ..backends.base import Values


def _same(a, b) -> bool:
    if isinstance(a, Values) or isinstance(b, Values):
        return True  # state, not settings
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype \
            and np.array_equal(a, b)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    try:
        return bool(a == b) and type(a) is type(b)
    except (TypeError, ValueError):
        return False


def upload_values(fix, backend) -> None:
    """Host Values of a restored fix onto the backend (device memory on cuda)."""
    for name, val in list(vars(fix).items()):
        if isinstance(val, Values):
            host = np.asarray(val.values())
            setattr(fix, name, backend.scalars(host, dtype=host.dtype))


class Resume:
    """``exact_fixes``: fix objects restored whole (Python path), continued without set-up.
    ``saved_fixes``: [(file entry, fix object)] offered to re-specified fixes of the same ID
    and style (script path, LAMMPS's rule; only styles with ``restart_global``).
    ``forces``: put the saved forces back (Python path)."""

    def __init__(self, header, arrays, exact_fixes=(), saved_fixes=None, forces=True):
        self.step = header["step"]
        self.dt = header["dt"]
        self.skin = header["neighbor"]["skin"]
        self.ago = header["ago"]
        self.x, self.ids = arrays["x"].copy(), arrays["ids"].copy()
        self.xhold = arrays.get("xhold")
        self.forces = arrays["f"].copy() if forces and header["forces_valid"] else None
        self.exact = {id(f) for f in exact_fixes}
        self.saved = list(saved_fixes or [])
        self.valid = False

    def _applies(self, sim) -> bool:
        st = sim.state
        return (sim.step == self.step and st.natoms == len(self.x) and np.array_equal(st.ids, self.ids)
                and np.array_equal(st.x, self.x))

    def rebuild(self, sim) -> None:
        """The set-up's neighbour build (instead of ``sim._rebuild(setup=True)``)."""
        self.valid = self._applies(sim)
        st, be = sim.state, sim.backend
        if not self.valid:
            sim._rebuild(setup=True)
            return
        if (self.xhold is None or self.ago is None or be.decides_rebuild_on_device or be.handles_domain
                or self.skin != sim.neighbor.skin):
            be.build_neighbors(st)  # the current positions: no sort, a fresh schedule
            sim._ago = 0
            return
        x_now, image_now = st.x, st.image.copy()
        st.x = np.array(self.xhold)
        try:
            be.build_neighbors(st)  # wraps nothing: the saved positions were wrapped at that build
        finally:
            st.x, st.image = x_now, image_now
        sim._ago = self.ago

    def after_forces(self, sim) -> None:
        """After the set-up force evaluation, before the fixes' set-up."""
        st, be = sim.state, sim.backend
        names = {(f.id, f.style) for f in sim.fixes}
        unused = [e for e, _ in self.saved if e["restart_global"] and (e["id"], e["style"]) not in names]
        if unused:
            sim.output.print("Unused restart file global fix info:\n"
                             + "\n".join(f"  fix style: {e['style']}, fix ID: {e['id']}" for e in unused))
        if not self.valid or self.forces is None:
            return
        be.sync_to_host(st)
        f = self.forces
        if not np.array_equal(st.ids, self.ids):  # a device reordered storage at its build
            where = np.empty(int(self.ids.max()) + 1, dtype=np.int64)
            where[self.ids] = np.arange(len(self.ids))
            f = f[where[st.ids]]
        st.f[...] = f
        be.sync_from_host(st)

    def continue_fix(self, sim, fix) -> bool:
        """True when ``fix`` continues exactly (its set-up is skipped); otherwise the caller
        runs its set-up, after the state LAMMPS restores was put into it."""
        if id(fix) in self.exact:
            if self.valid and sim.dt == self.dt:
                upload_values(fix, sim.backend)
                return True
            return False
        if not getattr(type(fix), "restart_global", False):
            return False
        for entry, saved in self.saved:
            if entry["id"] == fix.id and entry["style"] == fix.style:
                break
        else:
            return False
        sim.output.print(f"Resetting global fix info from restart file:\n  fix style: {fix.style}, fix ID: {fix.id}")
        mine, theirs = vars(fix), vars(saved)
        if (self.valid and sim.dt == self.dt and mine.keys() == theirs.keys()
                and all(_same(mine[k], theirs[k]) for k in mine)):
            # Re-specified with the same settings: it goes on where it stopped.
            mine.update(theirs)
            upload_values(fix, sim.backend)
            return True
        # Other settings: its state (the Values it keeps) is restored, its set-up runs.
        for k, val in theirs.items():
            if isinstance(val, Values) and isinstance(mine.get(k), Values) \
                    and np.shape(val.values()) == np.shape(mine[k].values()):
                mine[k] = Values(np.array(val.values(), copy=True))
        return False
