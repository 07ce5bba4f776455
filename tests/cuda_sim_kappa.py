"""cuda backend under the CUDA simulator with fix thermal/conductivity, viscosity, heat and
ehex, against the cpu backend (collected by test_cuda_simulator.py, run with
NUMBA_ENABLE_CUDASIM=1). The swaps, ehex and heat with a region run on the host after a sync
every N steps; heat without a region stays on the device. Tiny: 32 atoms, 20 steps."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

BASE = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
region hot block INF INF INF INF 0 0.5
region cold block INF INF INF INF 1 1.5
velocity all create 1.4 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fixes}
thermo_style custom step temp pe etotal press {extra}
thermo 5
run 20
"""

CASES = {
    "swaps": ("fix 2 all thermal/conductivity 5 z 4 swap 2\nfix 3 all viscosity 5 x z 4", "f_2 f_3"),
    "heat": ("fix 2 all heat 1 2.0 region hot\nfix 3 all heat 2 -1.0\nfix 4 all ehex 1 -2.0 region cold",
             "f_2 f_3 f_4"),
}


@pytest.mark.parametrize("key", list(CASES))
def test_cuda_equals_cpu(tmp_path, key):
    fixes, extra = CASES[key]
    path = tmp_path / "in.case"
    path.write_text(BASE.format(fixes=fixes, extra=extra))
    cpu, gpu = (mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda"))
    assert set(gpu.thermo) == set(cpu.thermo)
    for name in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[name], cpu.thermo[name], rtol=1e-10, atol=1e-12, err_msg=name)
    f2 = np.asarray(cpu.thermo["f_2"])
    assert np.abs(f2[1:] - f2[0]).max() > 1e-6  # the fix acted
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)


def test_heat_without_region_moves_nothing_between_host_and_device(tmp_path, monkeypatch):
    """fix heat on the whole group: the sums, the scale program and the shift stay on the
    device, so a step that prints nothing copies nothing."""
    from mdgpu import simulation
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import Transfers
    path = tmp_path / "in.heat"
    path.write_text(BASE.format(fixes="fix 3 all heat 1 -1.0", extra="f_3").replace("thermo 5", "thermo 10")
                    .replace("run 20", "run 12"))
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
