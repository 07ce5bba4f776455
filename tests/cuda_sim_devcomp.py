"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py in a subprocess with
NUMBA_ENABLE_CUDASIM=1; the LAMMPS tests of the same features are in test_devcomp.py): compute temp/chunk, fix_modify virial of the walls
and addforce, and the device-reduced computes (vacf, msd, ke, temp/com, pressure) against the
cpu backend; and the host copies a run makes for them. Tiny systems: the simulator runs each
thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

HEAD = """
units lj
boundary p p m
lattice fcc 0.8442
region box block 0 2 0 2 0 4
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 8811
mass 1 1.0
mass 2 2.0
velocity all create 1.2 4411 loop geom
velocity all ramp vy -0.6 0.6 z 0 4 sum yes
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix w all wall/lj93 zlo -0.6 1.0 1.0 2.5 zhi 6.6 1.0 1.0 2.5 units box
"""

TEMPCHUNK = HEAD + """
compute cc all chunk/atom bin/1d z lower 0.25 units reduced
compute tp all temp/partial 1 0 1
compute tc all temp/chunk cc temp kecom internal com yes
compute tb all temp/chunk cc temp bias tp adof 2 cdof 1
thermo_style custom step temp c_tc c_tb c_tc[1] c_tc[4] c_tb[2]
thermo 3
run 6
velocity all scale 1.1 temp tc bias yes
run 3
"""

VIRIAL = HEAD + """
region low block INF INF INF INF INF 1.5
group low region low
fix h all wall/harmonic zlo -0.3 2.0 1.0 1.5 units box
fix a low addforce 0.1 -0.2 0.3
fix_modify w virial yes
fix_modify a virial yes
compute pf all pressure NULL fix
thermo_style custom step temp press pxx pyy pzz pxy pxz pyz c_pf
thermo 3
run 6
"""

MEASURE = HEAD + """
compute m all msd com yes
compute m2 all msd
compute va all vacf
compute k all ke
compute tcom all temp/com
fix av all ave/time 1 3 3 c_m[4] c_va[4] c_k c_tcom c_m2[1]
thermo_style custom step temp press c_m[1] c_m[4] c_m2[4] c_va[1] c_va[4] c_k c_tcom f_av[1] f_av[2] f_av[3] f_av[4] f_av[5]
thermo 3
run 6
"""

PLAIN = HEAD + """
thermo_style custom step temp press
thermo 3
run 6
"""


def _run(tmp_path, text, backend):
    path = tmp_path / f"in.{backend}"
    path.write_text(text)
    sim = mdgpu.Simulation.from_lammps(str(path), backend=backend)
    sim.close()
    return sim


@pytest.mark.parametrize("text", [TEMPCHUNK, VIRIAL], ids=["temp-chunk", "fix-virial"])
def test_cuda_equals_cpu(tmp_path, text):
    cpu, gpu = _run(tmp_path, text, "cpu"), _run(tmp_path, text, "cuda")
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)


def test_device_computes_copy_no_state_to_the_host(tmp_path, monkeypatch):
    """MEASURE prints msd, vacf, ke and temp/com every 3 steps and averages them on every step
    (fix ave/time 1 3 3): it copies the whole state to the host exactly as often as a run
    printing step/temp/press only (the thermo steps, the run's end), so every evaluation and
    every sample reduced on the device; and its numbers equal the cpu backend's."""
    from mdgpu.backends.cuda import CUDABackend
    calls = []
    orig = CUDABackend.sync_to_host

    def counted(self, state):
        if self.n:  # before the run's set-up (msd, vacf at definition) there is nothing to copy
            calls.append(self.n)
        return orig(self, state)
    monkeypatch.setattr(CUDABackend, "sync_to_host", counted)
    _run(tmp_path, PLAIN, "cuda")
    plain = len(calls)
    calls.clear()
    gpu = _run(tmp_path, MEASURE, "cuda")
    assert plain > 0
    assert len(calls) == plain
    cpu = _run(tmp_path, MEASURE, "cpu")
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
