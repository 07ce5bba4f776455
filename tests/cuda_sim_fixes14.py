"""cuda backend under the CUDA simulator with the fixes of test_fixes14.py, against the cpu
backend (run by test_fixes14.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny systems:
the simulator runs each thread as Python."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# 32-atom fcc liquid: thermostats (csvr on all, Berendsen on a corner), springs, drag,
# gravity and recentering together.
LIQUID = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
region corner block 0 1 0 1 0 1
group corner region corner
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all temp/csvr 1.0 1.1 0.2 4928
fix 3 corner temp/berendsen 0.9 0.9 0.1
fix 4 corner spring tether 3.0 1.0 NULL 1.0 0.2
fix 5 all spring/self 0.3 xz
fix 6 all viscous 0.05
fix 7 all gravity 0.2 vector 1 1 0
fix 8 all recenter INIT INIT NULL
thermo_style custom step temp pe etotal press ecouple econserve
thermo 5
run 20
"""

# Slab between two walls of each style pair, y periodic.
SLAB = """
units lj
boundary p p f
lattice fcc 0.7
region box block 0 2 0 2 0 4
create_box 1 box
region inner block INF INF INF INF 0.6 3.3
create_atoms 1 region inner
mass 1 1.0
velocity all create 2.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all wall/lj93 zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.5 1.0 1.2
fix 3 all wall/lj126 zlo EDGE 0.5 1.0 2.0
fix 4 all wall/lj1043 zhi EDGE 0.5 1.0 2.0
fix 5 all wall/harmonic zlo EDGE 2.0 1.0 0.8
thermo_style custom step temp pe etotal press pzz
thermo 5
run 20
"""


def _both(tmp_path, text):
    path = tmp_path / "in.case"
    path.write_text(text)
    return [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]


@pytest.mark.parametrize("text", [LIQUID, SLAB], ids=["liquid", "walls"])
def test_cuda_equals_cpu(tmp_path, text):
    cpu, gpu = _both(tmp_path, text)
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.forces, cpu.forces, rtol=0, atol=1e-10)
    for fc, fg in zip(cpu.fixes, gpu.fixes):
        if hasattr(fc, "compute_scalar"):
            np.testing.assert_allclose(fg.compute_scalar(), fc.compute_scalar(), rtol=1e-10, atol=1e-12)


def test_fix_steps_move_nothing_between_host_and_device(tmp_path, monkeypatch):
    """The liquid's fixes (csvr's draws, the group sums, springs, drag, gravity, the shift) and
    the walls: no host<->device copy on a step that prints nothing."""
    from mdgpu import simulation
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import Transfers
    counter = Transfers(monkeypatch)
    per_step = {}
    orig = simulation.Simulation._thermo_due

    def due(self, step, last_step):
        if step > 1 and step - 1 not in per_step:
            per_step[step - 1] = counter.n - self._t0
        self._t0 = counter.n
        return orig(self, step, last_step)
    monkeypatch.setattr(simulation.Simulation, "_thermo_due", due)
    monkeypatch.setattr(simulation.Simulation, "_t0", 0, raising=False)
    # fixed faces read the lost-atom count at builds (the boundary's cost): walls in m dims
    slab = SLAB.replace("boundary p p f", "boundary p p m")
    for text in (LIQUID, slab):
        per_step.clear()
        path = tmp_path / "in.quiet"
        path.write_text(text.replace("thermo 5", "thermo 10").replace("run 20", "run 14"))
        mdgpu.Simulation.from_lammps(str(path), backend="cuda").close()
        quiet = {s: n for s, n in per_step.items() if s not in (10, 11)}
        assert len(quiet) >= 9
        assert all(n == 0 for n in quiet.values()), quiet
