"""``fix ID GROUP addforce fx fy fz [every N]``: after the pair forces (post_force, and at
set-up, as LAMMPS), add the constant force (force units) to every atom of the group, on steps
that are multiples of N (default 1). With ``fix_modify ID virial yes`` (off by default, as
LAMMPS) its virial F_a sum x_b (unwrapped positions of the group) enters the pressure; its
energy (fix_modify energy) is not tallied."""
from __future__ import annotations

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import fix_style
from ._force_args import components, refuse_region
from .base import Fix

USAGE = "fix ID GROUP addforce fx fy fz [every N]"


@fix_style("addforce")
class FixAddForce(Fix):
    in_minimize = True
    # fix_modify virial yes puts virial() into the pressure (off by default, as LAMMPS)
    virial_global_flag = True
    thermo_virial = False  # LAMMPS's min_setup/min_post_force: it acts during minimize too

    def __init__(self, fix_id, group, bit, force, every=1):
        super().__init__(fix_id, group, bit)
        if every <= 0:
            raise MdgpuError("fix addforce every must be a positive integer")
        self.force, self.every = list(force), every
        self.sc = Values(np.array(self.force + [0.0] * 3, dtype=np.float64))

    size_vector = 3
    extvector = True

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        parse.check_args(args, 3, USAGE)
        force = components("addforce", args, allow_null=False)
        every = 1
        k = 3
        while k < len(args):
            key = args[k]
            if key not in ("every", "region", "energy"):
                raise MdgpuError(f"unknown keyword {key} (usage: {USAGE})")
            if k + 2 > len(args):
                raise MdgpuError(f"missing value for keyword {key}")
            if key != "every":
                refuse_region("addforce", key)
            every = parse.integer(args[k + 1], "every")
            if every <= 0:
                raise MdgpuError("fix addforce every must be a positive integer")
            k += 2
        return cls(fix_id, group, bit, force, every=every)

    def setup(self, sim):
        from ._wall import refuse_virial_with_barostat
        refuse_virial_with_barostat(self, sim)
        # 0..2 the added force, 3..5 the group's force before it (f_ID[1..3])
        self.sc = sim.backend.scalars(np.array(self.force + [0.0] * 3, dtype=np.float64))
        self.post_force(sim)

    def post_force(self, sim):
        if sim.step % self.every:
            return
        sim.backend.group_reduce(sim.state, self.bit, "f", self.sc, 3)
        sim.backend.group_add(sim.state, self.bit, "f", self.sc, 0)

    def compute_vector(self, i, sim=None):
        """f_ID[i+1]: component i of the group's total force before the addition (force units)."""
        return float(self.sc.values()[3 + i])

    def virial(self, sim):
        """LAMMPS's addforce virial (xx yy zz xy xz yz): F_a times the sum over the group of
        the unwrapped x_b, at the current positions (the forces' step)."""
        if self.every != 1:
            from ..errors import NotSupportedError
            raise NotSupportedError("fix addforce every > 1 with fix_modify virial yes is not supported by mdgpu")
        be = sim.backend
        vsc = getattr(self, "_vsc", None)
        if vsc is None or getattr(self, "_vsc_backend", None) is not be:
            self._vsc = vsc = be.scalars(np.zeros(3))
            self._vsc_backend = be
        be.group_sum_unwrapped(sim.state, self.bit, vsc, 0)
        x = vsc.values()
        fx, fy, fz = self.force
        return np.array([fx * x[0], fy * x[1], fz * x[2], fx * x[1], fx * x[2], fy * x[2]])

    def virial_peratom(self, sim):
        """Per-atom virial (N x 6, storage order, host state): F_a x_b of each group atom."""
        if self.every != 1:
            from ..errors import NotSupportedError
            raise NotSupportedError("fix addforce every > 1 with fix_modify virial yes is not supported by mdgpu")
        st = sim.state
        out = np.zeros((st.natoms, 6))
        sel = st.in_group(self.bit)
        xu = st.unwrapped()[sel]
        fx, fy, fz = self.force
        out[sel] = np.stack([fx * xu[:, 0], fy * xu[:, 1], fz * xu[:, 2], fx * xu[:, 1], fx * xu[:, 2],
                             fy * xu[:, 2]], axis=1)
        return out
