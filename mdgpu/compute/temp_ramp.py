"""``compute ID GROUP temp/ramp VDIM VLO VHI DIM CLO CHI [units lattice|box]``: temperature
after subtracting a velocity ramp (LAMMPS's compute temp/ramp): component VDIM of the bias is
VLO + f (VHI - VLO), f = (x_DIM - CLO) / (CHI - CLO) clamped to [0, 1]; dof as compute temp.
Lengths and velocities are in lattice units by default (scaled when the compute is defined)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from ._host_temp import HostBiasTemp

VDIMS = {"vx": 0, "vy": 1, "vz": 2}
DIMS = {"x": 0, "y": 1, "z": 2}


def _atof(word):
    """C's atof, as LAMMPS reads these numbers: the longest numeric prefix, 0 if none."""
    import re
    m = re.match(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", word)
    return float(m.group(0)) if m else 0.0


@compute_style("temp/ramp")
class ComputeTempRamp(HostBiasTemp):
    def __init__(self, compute_id, group, bit, vdim, vlo, vhi, cdim, clo, chi, box_units):
        super().__init__(compute_id, group, bit)
        self.v_dim, self.v_lo, self.v_hi = vdim, vlo, vhi
        self.coord_dim, self.coord_lo, self.coord_hi = cdim, clo, chi
        self.scaled = box_units

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) < 6:
            raise MdgpuError("Illegal compute temp command")
        box = False
        k = 6
        while k < len(args):
            if args[k] == "units" and k + 1 < len(args) and args[k + 1] in ("box", "lattice"):
                box = args[k + 1] == "box"
                k += 2
            else:
                raise MdgpuError("Illegal compute temp/ramp command")
        if args[0] not in VDIMS or args[3] not in DIMS:
            raise MdgpuError("Illegal compute temp/ramp command")
        return cls(compute_id, group, bit, VDIMS[args[0]], _atof(args[1]), _atof(args[2]),
                   DIMS[args[3]], _atof(args[4]), _atof(args[5]), box)

    def at_definition(self, sim, spacing):
        """units lattice: velocities by the spacing of VDIM, coordinates by that of DIM."""
        if self.scaled:
            return
        sv, sx = float(spacing[self.v_dim]), float(spacing[self.coord_dim])
        self.v_lo, self.v_hi = sv * self.v_lo, sv * self.v_hi
        self.coord_lo, self.coord_hi = sx * self.coord_lo, sx * self.coord_hi
        self.scaled = True

    def bias(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        frac = (st.x[:, self.coord_dim] - self.coord_lo) / (self.coord_hi - self.coord_lo)
        frac = np.minimum(np.maximum(frac, 0.0), 1.0)
        b = np.zeros_like(st.v)
        b[sel, self.v_dim] = (self.v_lo + frac * (self.v_hi - self.v_lo))[sel]
        return b
