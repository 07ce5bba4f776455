"""fix wall/flow (LAMMPS's EXTRA-FIX FixWallFlow) against LAMMPS (the lammps module, same
process), on an input of our own modelled on examples/wall/in.wall.flow: the printed thermo
rows equal LAMMPS's and every velocity and position after the run agrees to 1e-10 (the same
RanMars draws in LAMMPS's storage order: atoms crossing walls and the periodic faces,
several runs, box and lattice units); LAMMPS's refusals as the same one-line errors; the
cuda backend's refusal."""
import numpy as np
import pytest

import mdgpu
from conftest import lammps_by_id, lammps_run, script_error, write

FLOW = """
units lj
atom_style atomic
lattice fcc 0.3
region sim_box block 0 10 0 4 0 3
boundary p p p
create_box 2 sim_box
region obst cylinder z 3 2 1.2 EDGE EDGE
create_atoms 1 box
group g_obst region obst
group g_flow subtract all g_obst
set group g_obst type 2
mass 1 1.0
mass 2 2.0
velocity g_flow create 0.4 4928459 rot yes dist gaussian
velocity g_obst set 0.0 0.0 0.0
pair_style lj/cut 1.122462
pair_coeff * * 1.0 1.0
pair_modify shift yes
neighbor 0.3 bin
neigh_modify delay 0 every 20 check no
fix 1 g_flow nve
{wall}
timestep 0.01
thermo_style custom step temp ke pe press
thermo 20
run 60
run 40
"""
WALLS = ["fix 2 g_flow wall/flow x 0.5 0.4 123 4 6.1 7 8.3 9",
         "fix 2 all wall/flow y 1.5 0.7 98765 2 3.0 7.5 units box",
         "fix 2 g_flow wall/flow z 0.8 0.4 5 1 1.5 units lattice"]


def _rows(text):
    out, on = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("Step"):
            on = True
        elif line.startswith("Loop time"):
            on = False
        elif on:
            out.append(line.split())
    return out


# The reference backend (all pairs) skips the displacement-triggered builds in a periodic box,
# so it wraps atoms back into the box at other steps than LAMMPS; the fix sees an atom past
# a periodic face as leaving its segment, so the reference case builds (and wraps) every step.
SAFE = "neigh_modify delay 0 every 1 check no"


@pytest.mark.parametrize("wall,backend", [(w, "cpu") for w in WALLS] + [(WALLS[0], "reference")])
def test_wall_flow_equals_lammps(tmp_path, wall, backend):
    text = FLOW.format(wall=wall)
    if backend == "reference":
        # (numpy all pairs: a shorter run, the same rows: 0..6 by 2, then 6..10)
        text = text.replace("neigh_modify delay 0 every 20 check no", SAFE).replace(
            "thermo 20\nrun 60\nrun 40", "thermo 2\nrun 6\nrun 4")
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    ref_v, ref_x = lammps_by_id(lmp, "v"), lammps_by_id(lmp, "x")
    lmp.close()
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend=backend, log=str(tmp_path / "log.mdgpu"))
    st = sim.state
    order = np.argsort(st.ids)
    assert st.natoms == len(ref_v) <= 500
    np.testing.assert_allclose(st.v[order], ref_v, rtol=0, atol=1e-10)
    np.testing.assert_allclose(st.x[order], ref_x, rtol=0, atol=1e-10)
    ref = _rows((tmp_path / "log.lammps").read_text())
    ours = _rows((tmp_path / "log.mdgpu").read_text())
    assert len(ref) == 7 and ours == ref
    sim.close()


def test_wall_flow_regenerates_velocities(tmp_path):
    """Without the fix the same run ends elsewhere: the comparison above tests the fix."""
    text = FLOW.format(wall=WALLS[0])
    with_fix = lammps_by_id(lammps_run(text), "v")
    without = lammps_by_id(lammps_run(FLOW.format(wall="")), "v")
    assert np.abs(with_fix - without).max() > 0.1


@pytest.mark.parametrize("args,message", [
    ("x 0.5 0.4 123", "Illegal fix wall/flow command: missing argument(s)"),
    ("w 0.5 0.4 123 1 5", "Illegal fix wall/flow argument: axis must by x or y or z, but w specified"),
    ("x 0 0.4 123 1 5", "Illegal fix wall/flow argument: velocity cannot be 0"),
    ("x -0.5 0.4 123 1 5", "Illegal fix wall/flow argument: negative direction is not supported yet"),
    ("x 0.5 0.4 0 1 5", "Illegal fix wall/flow argument: random seed must be positive integer"),
    ("x 0.5 0.4 123 0 5", "Illegal fix wall/flow argument: wall count must be positive integer"),
    ("x 0.5 0.4 123 2 5", "Wrong fix wall/flow wall count"),
    ("x 0.5 0.4 123 1 5 units nope", "Wrong fix wall/flow units command"),
    ("x 0.5 0.4 123 1 5 unit box", "Wrong fix wall/flow units command"),
    ("x 0.5 0.4 123 2 6 5", "Wrong fix wall/flow wall ordering or some walls are outside simulation domain"),
    ("x 0.5 0.4 123 1 11", "Wrong fix wall/flow wall ordering or some walls are outside simulation domain"),
    ("x 0.5 0.4 123 2 5 5", "Wrong fix wall/flow wall ordering or some walls are outside simulation domain"),
])
def test_wall_flow_refusals_as_lammps(tmp_path, args, message):
    text = FLOW.split("fix 1 g_flow nve")[0] + f"fix 2 all wall/flow {args}\n"
    assert script_error(write(tmp_path, text)).endswith(f"fix: {message}")


def test_wall_flow_refused_on_cuda(tmp_path):
    from mdgpu.errors import NotSupportedError
    from mdgpu.fix.wall_flow import FixWallFlow

    class Cuda:
        name = "cuda"
    fix = FixWallFlow.from_args("2", "all", 1, "x 0.5 0.4 123 1 5".split())
    sim = type("S", (), {"backend": Cuda()})()
    with pytest.raises(NotSupportedError, match="^fix wall/flow on the cuda backend is not supported by mdgpu$"):
        fix.setup(sim)
