"""cuda backend under the CUDA simulator with computes (temp, temp/partial via fix_modify
temp, temp/com via temp/rescale, pressure, ke), against the cpu backend (run by
test_computes.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny: 32 atoms, 12 steps."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

TEXT = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
region lower block INF INF INF INF INF 1.0
group lower region lower
group upper subtract all lower
velocity all create 1.4 87287 loop geom
velocity all ramp vx 0.0 1.0 z 0.0 2.0 sum yes
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
compute tyz all temp/partial 0 1 1
compute tcom upper temp/com
compute kup upper ke
compute pyz all pressure tyz
fix 1 all nvt temp 1.0 1.0 0.5
fix_modify 1 temp tyz
fix 2 upper temp/rescale 2 1.0 1.0 0.02 0.5
fix_modify 2 temp tcom
thermo_style custom step temp pe press c_tyz c_tyz[2] c_tcom c_kup c_pyz c_pyz[3] f_1 f_2
thermo 4
run 12
"""


def _run(tmp_path, backend, text=TEXT):
    path = tmp_path / f"in.{backend}"
    path.write_text(text)
    return mdgpu.Simulation.from_lammps(str(path), backend=backend)


def test_cuda_equals_cpu(tmp_path):
    cpu, gpu = _run(tmp_path, "cpu"), _run(tmp_path, "cuda")
    assert set(gpu.thermo) == set(cpu.thermo) and len(cpu.thermo["c_tyz"]) == 4
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)


def test_thermo_modify_temp_on_cuda(tmp_path):
    """thermo_modify temp tyz: Temp is the temp/partial compute's value and thermo's
    pressure uses it too (LAMMPS resets thermo_press's temperature), equal to c_pyz."""
    gpu = _run(tmp_path, "cuda", TEXT.replace("thermo 4", "thermo_modify temp tyz\nthermo 4").replace("run 12", "run 8"))
    np.testing.assert_array_equal(gpu.thermo["Temp"], gpu.thermo["c_tyz"])
    np.testing.assert_array_equal(gpu.thermo["Press"], gpu.thermo["c_pyz"])


def test_quiet_steps_move_nothing_between_host_and_device(tmp_path, monkeypatch):
    """The thermostat's temp/partial and temp/com reductions, the bias removal and the
    scaling stay on the device: no host<->device copy on a step that prints nothing."""
    from mdgpu import simulation
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import Transfers
    path = tmp_path / "in.quiet"
    path.write_text(TEXT.replace("thermo 4", "thermo 10").replace("run 12", "run 12"))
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
    assert len(quiet) >= 8
    assert all(n == 0 for n in quiet.values()), quiet
