"""``fix ID GROUP nve``: velocity Verlet for the atoms of the group (the backend's fused kernels)."""
from __future__ import annotations

from ..styles import fix_style
from .base import Fix, half_dtf


@fix_style("nve")
class FixNVE(Fix):
    time_integrate = True

    def initial_integrate(self, sim):
        sim.backend.initial_integrate(sim.state, sim.dt, half_dtf(sim), self.bit)

    def final_integrate(self, sim):
        sim.backend.final_integrate(sim.state, half_dtf(sim), self.bit)

    def segment_ops(self, sim):
        """Its compiled path in a cpu run segment (mdgpu/backends/cpu/segments.py)."""
        return [("initial_integrate", "nve_initial", self.bit, ()), ("final_integrate", "nve_final", self.bit, ())]
