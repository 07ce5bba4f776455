"""cuda backend under the CUDA simulator for 2-D boxes, shrink-wrapped and fixed boundaries,
against the cpu backend (run by test_boundary.py in a subprocess with NUMBA_ENABLE_CUDASIM=1).
Tiny systems: the simulator runs each thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# z extent 1 < the cutoff: images along z would add forces, so this fails if the grid made any.
TWO_D = """
units lj
dimension 2
boundary {boundary}
region box block 0 7 0 7 -0.5 0.5 units box
create_box 1 box
create_atoms 1 random 30 4321 NULL overlap 1.0 maxtry 100 units box
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
neigh_modify every 1 delay 0 check yes
thermo_style custom step temp pe etotal press pxx pyy xlo xhi ylo yhi vol atoms
thermo 5
fix 1 all nve
run 20
"""

SLAB = """
units lj
boundary p s m
lattice fcc 0.8442
region box block 0 2 0 3 0 2
create_box 1 box
region slab block INF INF 1 2 INF INF
create_atoms 1 region slab
mass 1 1.0
velocity all create 2.5 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
thermo_style custom step temp pe etotal press ylo yhi zlo zhi vol atoms
thermo 5
fix 1 all nve
run 20
"""

LOST = """
boundary f p p
region b block 0 10 0 10 0 10 units box
create_box 1 b
create_atoms 1 single 5 5 5 units box
create_atoms 1 single 9.9 2 2 units box
create_atoms 1 single 1 2 2 units box
create_atoms 1 single 8.0 7 7 units box
mass 1 1.0
velocity all set 3.0 0 0 units box
pair_style lj/cut 2.5
pair_coeff 1 1 1 1
thermo_style custom step atoms temp ke pe press
thermo_modify lost ignore
thermo 5
fix 1 all nve
run 20
"""


# The 2-D acceptance slab in small: hex lattice, shrink-wrapped x and y, two types set by
# region, fix langevin (which also pushes along z) followed by fix enforce2d keeping the motion
# in the plane (its set-component primitive on the device).
HEX_SLAB = """
units lj
dimension 2
boundary s s p
lattice hex 0.8
region box block 0 5 0 3 -0.5 0.5
create_box 2 box
create_atoms 1 box
region upper block INF INF 1.5 INF INF INF
set region upper type 2
mass * 1.0
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
pair_coeff 1 2 1.2 1.0
velocity all create 0.5 87287 loop geom
fix 1 all nve
fix 3 all langevin 0.5 0.5 1.0 48279
fix 2 all enforce2d
thermo_style custom step temp pe etotal press xlo xhi ylo yhi
thermo 5
run 20
"""


def _both(tmp_path, text):
    path = tmp_path / "in.case"
    path.write_text(text)
    return [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]


@pytest.mark.parametrize("text", [TWO_D.format(boundary="p p p"), TWO_D.format(boundary="s m p"), SLAB, LOST,
                                  HEX_SLAB],
                         ids=["2d-periodic", "2d-s-m-p", "slab-p-s-m", "fixed-lost", "2d-hex-slab-enforce2d"])
def test_cuda_equals_cpu(tmp_path, text):
    cpu, gpu = _both(tmp_path, text)
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    assert gpu.state.box.lo.tolist() == pytest.approx(cpu.state.box.lo.tolist(), rel=1e-13)
    assert gpu.state.box.hi.tolist() == pytest.approx(cpu.state.box.hi.tolist(), rel=1e-13)


def test_cuda_2d_forces_equal_cpu(tmp_path):
    cpu, gpu = _both(tmp_path, TWO_D.format(boundary="p p p").replace("run 20", "run 0"))
    scale = np.abs(cpu.forces).max()
    assert scale > 1.0
    assert np.abs(gpu.forces - cpu.forces).max() <= 1e-12 * scale
    assert (gpu.forces[:, 2] == 0.0).all()


def test_2d_slab_steps_move_nothing_between_host_and_device(tmp_path, monkeypatch):
    """The hex slab (s s p, langevin + enforce2d, a build check every step): no host<->device
    copy on a step that prints nothing — the shrink-wrap, the set-component of enforce2d and
    the langevin stream all stay on the device."""
    import sys
    from mdgpu import simulation
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import Transfers
    path = tmp_path / "in.slab"
    path.write_text(HEX_SLAB.replace("thermo 5", "thermo 10").replace("run 20", "run 14"))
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
    mdgpu.Simulation.from_lammps(str(path), backend="cuda").close()
    quiet = {s: n for s, n in per_step.items() if s not in (10, 11)}
    assert len(quiet) >= 9
    assert all(n == 0 for n in quiet.values()), quiet
