"""``compute ID GROUP temp/chunk chunkID [temp kecom internal ...] [com yes|no] [bias bID]
[adof N] [cdof N]``: LAMMPS's compute temp/chunk.

Only group atoms that are in a chunk (ichunk > 0) count. The scalar is
T = mvv2e sum m |v - c|^2 / (dof kB), dof = Nchunk cdof + adof Ncount (Ncount: counted atoms,
at every evaluation; adof default the dimension, cdof 0); c is the atom's chunk centre-of-mass
velocity with ``com yes``, else 0. The vector is the KE tensor of v - c (energy units). With
``bias bID`` the bias of that temperature compute is removed first (LAMMPS's remove_bias_all)
and c is 0. Per-chunk values (a global array, Nchunk rows, one column per value):
``temp`` the chunk's temperature (dof cdof + adof n_chunk), ``kecom`` 1/2 M |vcm|^2 and
``internal`` 1/2 sum m |v - vcm|^2 (energy units), vcm always from the (bias-removed) velocities.

``com yes`` makes the chunk vcm a velocity bias (tempbias), removed and restored by
``velocity ... temp ID bias yes`` and by a thermostat given the compute (fix_modify ID temp),
from the chunk each atom is in (none: no bias). The chunk vcm is computed at most once per step,
as LAMMPS's. LAMMPS's temp/chunk never sets the compute's dof that thermostats read (it stays 0),
so fix temp/rescale given it does nothing; here too. Chunk assignment is a host computation
(compute chunk/atom), so this compute evaluates on the host copy of the state: on the cuda
backend each evaluation copies the state to the host, and a thermostat cannot use it there
(NotSupportedError from HostBiasTemp).
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..errors import MdgpuError
from ..styles import compute_style
from ._host_temp import PAIRS, HostBiasTemp
from .chunk_atom import find_chunk

VALUES = ("temp", "kecom", "internal")


def _boolean(word):
    if word in ("yes", "on", "true", "1"):
        return True
    if word in ("no", "off", "false", "0"):
        return False
    raise MdgpuError(f"Expected boolean parameter instead of '{word}' in input script or data file")


@compute_style("temp/chunk")
class ComputeTempChunk(HostBiasTemp):
    array_flag = False
    extarray = False

    def __init__(self, compute_id, group, bit, chunk_id, values=(), com=False, bias=None, adof=None, cdof=0.0):
        super().__init__(compute_id, group, bit)
        self.chunk_id, self.values = chunk_id, tuple(values)
        self.com, self.id_bias, self.adof, self.cdof = com, bias, adof, cdof
        self.tempbias = com  # LAMMPS: only com yes makes it a bias compute
        self.array_flag = bool(self.values)
        self.size_array_cols = len(self.values)
        self.chunk = None

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if not args:
            raise MdgpuError("Illegal compute temp/chunk command: missing argument(s)")
        find_chunk(sim, args[0], "compute temp/chunk")
        k = 1
        values = []
        while k < len(args) and args[k] in VALUES:
            values.append(args[k])
            k += 1
        com, bias, adof, cdof = False, None, None, 0.0
        while k < len(args):
            key = args[k]
            if key not in ("com", "bias", "adof", "cdof") or k + 2 > len(args):
                raise MdgpuError("Illegal compute temp/chunk command")
            val = args[k + 1]
            if key == "com":
                com = _boolean(val)
            elif key == "bias":
                bias = val
            elif key == "adof":
                adof = parse.number(val)
            else:
                cdof = parse.number(val)
            k += 2
        if bias is not None:
            tb = getattr(sim, "computes", {}).get(bias)
            if tb is None:
                raise MdgpuError(f"Could not find compute {bias} for temperature bias")
            if not tb.tempflag:
                raise MdgpuError("Bias compute does not calculate temperature")
            if not tb.tempbias:
                raise MdgpuError("Bias compute does not calculate a velocity bias")
        if com and bias is not None:
            raise MdgpuError("Cannot use both com and bias with compute temp/chunk")
        return cls(compute_id, group, bit, args[0], values, com, bias, adof, cdof)

    def init(self, sim):
        super().init(sim)
        self.chunk = find_chunk(sim, self.chunk_id, "compute temp/chunk")
        if self.id_bias is not None and self.id_bias not in sim.computes:
            raise MdgpuError(f"Could not find compute {self.id_bias} for temperature bias")

    @property
    def size_array_rows(self):
        return getattr(self.chunk, "nchunk", 0) if self.chunk is not None else 0

    def _adof(self, sim):
        return float(sim.dimension if self.adof is None else self.adof)

    # --- per-chunk sums on the host state ------------------------------------------------
    def _chunks(self, sim):
        """(nchunk, ichunk - 1 of the counted atoms, their selection, mass, bias-removed v)."""
        if self.chunk is None:
            self.chunk = find_chunk(sim, self.chunk_id, "compute temp/chunk")
        st = sim.state
        sim.backend.sync_to_host(st)
        n = self.chunk.setup_chunks(sim)
        ichunk = self.chunk.compute_ichunk(sim)
        v = st.v
        if self.id_bias is not None:
            tb = sim.computes[self.id_bias]
            tb.scalar(sim)  # LAMMPS evaluates the bias compute if it has not been this step
            v = v - tb.bias_all(sim)
        sel = st.in_group(self.bit) & (ichunk > 0)
        return n, ichunk[sel] - 1, sel, st.per_atom_mass()[sel], v[sel]

    def _vcm(self, sim, n, idx, m, v):
        """Chunk vcm and mass, computed at most once per step as LAMMPS's (comstep): a later
        evaluation in the same step (after a velocity command, a thermostat) reuses them."""
        cached = getattr(self, "_vcm_step", None)
        if cached is not None and cached[0] == sim.step and len(cached[1]) == n:
            return cached[1], cached[2]
        mass = np.bincount(idx, weights=m, minlength=n)
        p = np.stack([np.bincount(idx, weights=m * v[:, d], minlength=n) for d in range(3)], axis=1)
        safe = np.where(mass > 0.0, mass, 1.0)[:, None]
        vcm = np.where(mass[:, None] > 0.0, p / safe, 0.0)
        self._vcm_step = (sim.step, vcm, mass)
        return vcm, mass

    def _thermal(self, sim):
        n, idx, sel, m, v = self._chunks(sim)
        self.nchunk_last, self.count_last = n, len(idx)
        if self.com:
            vcm, _ = self._vcm(sim, n, idx, m, v)
            self._last_vcm = (vcm, idx, sel)
            v = v - vcm[idx]
        return sel, m, v

    def bias(self, sim):
        """The chunk vcm of each atom in a chunk (LAMMPS's remove_bias: any atom with a chunk,
        whatever its group), zeros elsewhere."""
        st = sim.state
        b = np.zeros_like(st.v)
        if not self.com:
            return b
        n, idx, sel, m, v = self._chunks(sim)
        vcm, _ = self._vcm(sim, n, idx, m, v)
        ichunk = self.chunk.compute_ichunk(sim)
        inside = ichunk > 0
        b[inside] = vcm[ichunk[inside] - 1]
        return b

    def bias_all(self, sim):
        """remove_bias_all: the chunk vcm for the compute's group atoms in a chunk."""
        b = self.bias(sim)
        b[~sim.state.in_group(self.bit)] = 0.0
        return b

    # --- what consumers read --------------------------------------------------------------
    def compute_scalar(self, sim):
        _, m, vt = self._thermal(sim)
        t = float((m * (vt * vt).sum(axis=1)).sum())
        dof = self.nchunk_last * self.cdof + self._adof(sim) * self.count_last
        self.dof_last = dof
        u = sim.units
        self.tfactor = u.mvv2e / (dof * u.boltz) if dof > 0.0 else 0.0
        if dof < 0.0 and self.count_last > 0:
            raise MdgpuError("Temperature compute degrees of freedom < 0")
        return t * self.tfactor

    def compute_vector(self, sim):
        _, m, vt = self._thermal(sim)
        return np.array([float((m * vt[:, a] * vt[:, b]).sum()) for a, b in PAIRS]) * sim.units.mvv2e

    def array(self, sim):
        """Nchunk x len(values): the per-chunk values, once per step."""
        return self._cached("array", sim, self.compute_array)

    def compute_array(self, sim):
        n, idx, _, m, v = self._chunks(sim)
        vcm, mass = self._vcm(sim, n, idx, m, v)
        u = sim.units
        out = np.zeros((n, len(self.values)))
        for j, what in enumerate(self.values):
            if what == "temp":
                vt = v - vcm[idx] if self.com else v
                s = np.bincount(idx, weights=m * (vt * vt).sum(axis=1), minlength=n)
                count = np.bincount(idx, minlength=n)
                dof = self.cdof + self._adof(sim) * count
                out[:, j] = np.where(dof > 0.0, u.mvv2e / (np.where(dof > 0.0, dof, 1.0) * u.boltz), 0.0) * s
            elif what == "kecom":
                out[:, j] = 0.5 * u.mvv2e * mass * (vcm * vcm).sum(axis=1)
            else:
                vt = v - vcm[idx]
                out[:, j] = 0.5 * u.mvv2e * np.bincount(idx, weights=m * (vt * vt).sum(axis=1), minlength=n)
        return out

    # --- thermostat use (fix_modify ID temp) ----------------------------------------------
    def dof_compute(self, sim):
        """LAMMPS's temp/chunk keeps its dof local to compute_scalar: the compute's ``dof``
        that thermostats read stays 0 (fix temp/rescale and temp/berendsen then do nothing,
        as LAMMPS's), so it is never set here."""

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        factor = self._host(sc)[factor_slot]
        if factor == 1.0:
            return
        st = sim.state
        sel = st.in_group(bit)
        if not self.com:
            st.v[sel] *= factor
            return
        b = self._bias_of_last(sim)
        st.v[sel] = b[sel] + factor * (st.v[sel] - b[sel])

    def _bias_of_last(self, sim):
        """The chunk vcm of the last temperature evaluation (LAMMPS's vcmall of comstep)."""
        last = getattr(self, "_last_vcm", None)
        if last is None:
            return self.bias(sim)
        vcm, _, _ = last
        ichunk = self.chunk.compute_ichunk(sim)
        b = np.zeros_like(sim.state.v)
        inside = ichunk > 0
        b[inside] = vcm[ichunk[inside] - 1]
        return b

    def lock_length(self, sim):
        """Rows of the per-chunk array (LAMMPS's lock_length: the chunk compute's set-up)."""
        if self.chunk is None:
            self.chunk = find_chunk(sim, self.chunk_id, "compute temp/chunk")
        sim.backend.sync_to_host(sim.state)
        return self.chunk.setup_chunks(sim)
