"""``fix ID GROUP enforce2d``: zero the z component of velocity and force of the group after
the forces (post_force, and at set-up), as LAMMPS; a 3-D simulation is refused at the run."""
from __future__ import annotations

from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix


@fix_style("enforce2d")
class FixEnforce2D(Fix):
    in_minimize = True  # LAMMPS's min_setup/min_post_force: it acts during minimize too

    def setup(self, sim):
        if sim.state.box.dimension == 3:
            raise MdgpuError("Cannot use fix enforce2d with 3d simulation")
        self.post_force(sim)

    def post_force(self, sim):
        sim.backend.group_set(sim.state, self.bit, "v", 2, 0.0)
        sim.backend.group_set(sim.state, self.bit, "f", 2, 0.0)
