"""The minimiser's per-atom vector algebra on the host backends (reference, cpu): numpy
arrays in storage order, N x 3 float64, beside the state's x, v, f.

A min style names its vectors: the state's "x", "v", "f" and the minimiser's own "x0" (the
line search's origin), "g" (the previous force of cg), "h" (the search direction) and
"xhold" (positions at the last neighbour build). Every operation is the numpy expression
the min styles evaluated before this interface existed, so host results stay bit for bit
what they were (and equal LAMMPS's printed rows). The cuda backend implements the same
interface with device kernels (cuda/min_vectors.py).
"""
from __future__ import annotations

import numpy as np

# reduce() kinds: sum of a*b; max |a| over components; max a^2 over components; max over
# atoms of |a|^2
DOT, ABSMAX, SQMAX, ATOM_SQMAX = range(4)
OWN = ("x0", "g", "h", "xhold")


class HostMinVectors:
    """Vectors of one minimisation of ``sim`` (host arrays; see the module docstring)."""

    def __init__(self, sim):
        self.sim = sim
        self.x0 = self.g = self.h = self.xhold = None
        self._ids = None

    # --- access -------------------------------------------------------------------------------
    def _get(self, name):
        if name in OWN:
            return getattr(self, name)
        return getattr(self.sim.state, name)

    def _set(self, name, value):
        st = self.sim.state
        if name in OWN:
            setattr(self, name, value)
        elif name == "v":
            st.v[:] = value  # in place, as the damped-dynamics styles always wrote it
        else:
            setattr(st, name, value)

    def host(self, name) -> np.ndarray:
        """The N x 3 host array of ``name`` (tests and diagnostics)."""
        return np.asarray(self._get(name))

    # --- updates --------------------------------------------------------------------------------
    def copy(self, dst, src):
        """dst = src."""
        self._set(dst, self._get(src).copy())

    def lincomb(self, dst, a, sa, b, sb):
        """dst = a * sa + b * sb (the sa term left out when a == 0; a == 1 adds sa unscaled)."""
        B = self._get(sb)
        if a == 0.0:
            val = b * B
        elif a == 1.0:
            val = self._get(sa) + b * B
        else:
            val = a * self._get(sa) + b * B
        self._set(dst, val)

    def force_step(self, dt, accumulate):
        """v = v + dt ftm2v / m f (``accumulate``) or v = dt ftm2v / m f: one velocity step of
        the damped-dynamics styles (dt: time units)."""
        st = self.sim.state
        dtfm = (dt * self.sim.units.ftm2v / st.per_atom_mass())[:, None]
        if accumulate:
            st.v += dtfm * st.f
        else:
            st.v[:] = dtfm * st.f

    def zero(self, name):
        self._get(name)[:] = 0.0

    # --- reductions -------------------------------------------------------------------------------
    def reduce(self, *ops):
        """[value of each (kind, a, b)]: DOT a.b, ABSMAX max |a|, SQMAX max a^2 (components),
        ATOM_SQMAX max over atoms of |a|^2; 0 for an empty system."""
        out = []
        for kind, a, b in ops:
            A = self._get(a)
            if kind == DOT:
                out.append(float((A * self._get(b)).sum()))
            elif not A.size:
                out.append(0.0)
            elif kind == ABSMAX:
                out.append(float(np.abs(A).max()))
            elif kind == SQMAX:
                out.append(float((A * A).max()))
            else:
                out.append(float((A * A).sum(axis=1).max()))
        return out

    def moved(self, trigger) -> bool:
        """Whether an atom moved more than sqrt(trigger) since the positions in xhold."""
        st = self.sim.state
        return bool(st.natoms and (((st.x - self.xhold) ** 2).sum(axis=1) > trigger).any())

    # --- neighbour rebuilds -----------------------------------------------------------------------
    def begin_rebuild(self):
        """Before a neighbour build that may reorder storage."""
        self._ids = self.sim.state.ids.copy()

    def end_rebuild(self):
        """After the build: the minimiser's vectors follow their atoms (by id)."""
        before, after = self._ids, self.sim.state.ids
        self._ids = None
        if before is None or np.array_equal(before, after):
            return
        where = np.empty(int(max(before.max(), after.max())) + 1, dtype=np.int64)
        where[before] = np.arange(len(before))
        perm = where[after]
        for name in OWN:
            vec = getattr(self, name)
            if vec is not None:
                setattr(self, name, vec[perm])

    def after_evaluation(self):
        """After a force evaluation (nothing to do on the host)."""

    def reset_x0(self, box):
        """x0 keeps the image of the atoms' unwrapped positions: shift it where a rebuild's
        wrap moved x, by the periodic images of ``box`` (LAMMPS's FixMinimize::reset_coords)."""
        x = self.sim.state.x
        d = self.x0 - x
        if box.triclinic:  # a wrap moved x by a combination of the edge vectors
            self.x0 = x + box.minimum_image(d)
            return
        for k in range(3):
            if not box.periodic[k]:
                continue
            L = box.lengths[k]
            shift = np.round(d[:, k] / L)
            moved = shift != 0.0
            if moved.any():
                self.x0[moved, k] = x[moved, k] + (d[moved, k] - shift[moved] * L)

    def close(self):
        """End of the minimisation."""
