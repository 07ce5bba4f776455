"""``fix ID GROUP wall/flow AXIS VFLOW T SEED N W1 ... WN [units lattice|box]`` (LAMMPS's
EXTRA-FIX FixWallFlow): N transparent walls normal to AXIS cut the box (with its two faces) into
segments; at the end of every step an atom of the group whose segment changed (leaving the box
counts as segment -1) gets a new velocity: along AXIS from the flux-weighted Maxwell
distribution of a gas drifting at VFLOW (temperature T), across AXIS from the Maxwell
distribution at T. Wall positions are in lattice spacings of AXIS by default.

Random numbers: one RanMars(SEED) stream, two uniforms and two gaussians per regenerated atom,
atoms visited in LAMMPS's storage order (``sim.stream_order()``), so a LAMMPS script gives
LAMMPS's velocities. Segments are kept by atom ID (storage order changes at sorts). The fix
works on the host arrays: host backends only (on cuda it refuses at set-up).
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..parse import integer, number
from ..random_mars import RanMars, mars_gaussian, mars_uniform
from ..styles import fix_style
from .base import Fix

MY_PIS = 1.77245385090551602729    # sqrt(pi), LAMMPS's MathConst::MY_PIS
MY_SQRT2 = 1.41421356237309504880
NEWTON_STEPS = 10
SAVE = 101                          # where mars_gaussian keeps its pending deviate in the state


@fix_style("wall/flow")
class FixWallFlow(Fix):
    style = "wall/flow"
    conserves_energy = False

    def __init__(self, fix_id, group, bit, axis, vflow, temp, seed, walls, lattice_units):
        super().__init__(fix_id, group, bit)
        self.axis, self.vflow, self.temp, self.seed = axis, vflow, temp, seed
        self.wall_args, self.lattice_units = walls, lattice_units
        self.rng = np.concatenate([RanMars(seed).vec, np.zeros(2)])  # + gaussian's pending pair
        self.segment_by_id = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 6:
            raise MdgpuError("Illegal fix wall/flow command: missing argument(s)")
        if args[0] not in ("x", "y", "z"):
            raise MdgpuError(f"Illegal fix wall/flow argument: axis must by x or y or z, but {args[0]} specified")
        axis = "xyz".index(args[0])
        vflow = number(args[1])
        if vflow == 0.0:
            raise MdgpuError("Illegal fix wall/flow argument: velocity cannot be 0")
        if vflow < 0.0:
            raise MdgpuError("Illegal fix wall/flow argument: negative direction is not supported yet")
        temp = number(args[2])
        seed = integer(args[3])
        if seed <= 0:
            raise MdgpuError("Illegal fix wall/flow argument: random seed must be positive integer")
        count = integer(args[4])
        if count <= 0:
            raise MdgpuError("Illegal fix wall/flow argument: wall count must be positive integer")
        rest = args[5:]
        if len(rest) not in (count, count + 2):
            raise MdgpuError("Wrong fix wall/flow wall count")
        lattice_units = True
        if len(rest) == count + 2:
            if rest[-2] != "units" or rest[-1] not in ("box", "lattice"):
                raise MdgpuError("Wrong fix wall/flow units command")
            lattice_units = rest[-1] == "lattice"
        walls = [number(w) for w in rest[:count]]
        return cls(fix_id, group, bit, axis, vflow, temp, seed, walls, lattice_units)

    def at_definition(self, sim, spacing):
        """The walls with the box faces along the axis, as LAMMPS's constructor fixes them."""
        box = sim.state.box
        scale = float(spacing[self.axis]) if self.lattice_units else 1.0
        walls = [float(box.lo[self.axis])] + [w * scale for w in self.wall_args] + [float(box.hi[self.axis])]
        if any(b <= a for a, b in zip(walls, walls[1:])):
            raise MdgpuError("Wrong fix wall/flow wall ordering or some walls are outside simulation domain")
        self.walls = np.array(walls)
        u = sim.units
        self.kT = u.boltz * self.temp / u.mvv2e

    def _segments(self, pos):
        """LAMMPS's compute_current_segment: index of [w_k, w_k+1) holding pos, -1 outside."""
        seg = np.searchsorted(self.walls, pos, side="right") - 1
        return np.where((pos >= self.walls[0]) & (pos < self.walls[-1]), seg, -1)

    def setup(self, sim):
        """LAMMPS's init(): the segment of every atom (the group's or not) when a run starts."""
        if sim.backend.name == "cuda":
            raise NotSupportedError("fix wall/flow on the cuda backend is not supported by mdgpu")
        st = sim.state
        sim.backend.sync_to_host(st)
        size = int(st.ids.max()) + 1 if st.natoms else 1
        table = np.full(size, -1, dtype=np.int64)
        if self.segment_by_id is not None:
            keep = min(size, len(self.segment_by_id))
            table[:keep] = self.segment_by_id[:keep]
        table[st.ids] = self._segments(st.x[:, self.axis])
        self.segment_by_id = table

    def end_of_step(self, sim):
        st = sim.state
        be = sim.backend
        be.sync_to_host(st)
        order = sim.stream_order()
        order = order[st.in_group(self.bit)[order]]
        ids = st.ids[order]
        seg = self._segments(st.x[order, self.axis])
        moved = seg != self.segment_by_id[ids]
        self.segment_by_id[ids] = seg
        if not moved.any():
            return
        for i in order[moved]:
            self._new_velocity(st, int(i))
        be.sync_from_host(st)

    def _new_velocity(self, st, i):
        """LAMMPS's generate_velocity for storage index i (same operations, same draws)."""
        vec = self.rng
        mass = float(st.mass[st.types[i]])
        gamma = 1.0 / math.sqrt(2.0 * self.kT / mass)
        delta = gamma * self.vflow
        edd = math.exp(-delta * delta) / MY_PIS + delta * math.erf(delta)
        threshold = 0.5 * (1.0 + delta / edd)
        direction = 1.0
        if mars_uniform(vec) > threshold:
            delta, direction = -delta, -direction
        xi = mars_uniform(vec) * (edd + delta)
        x = (math.sqrt(delta * delta + 2) - delta) * 0.5
        for _ in range(NEWTON_STEPS):
            x -= (math.exp(x * x) * MY_PIS * (xi - delta * math.erfc(x)) - 1.0) / (x + delta) * 0.5
        a = self.axis
        st.v[i, a] = (x + delta) / gamma * direction
        st.v[i, (a + 1) % 3] = mars_gaussian(vec, SAVE) / (gamma * MY_SQRT2)
        st.v[i, (a + 2) % 3] = mars_gaussian(vec, SAVE) / (gamma * MY_SQRT2)
