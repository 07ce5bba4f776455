"""cuda backend under the CUDA simulator with fix npt (iso) and fix nph (aniso, dilate GROUP)
against the cpu backend (run by test_npt.py in a subprocess with NUMBA_ENABLE_CUDASIM=1), and
the transfer check: no host<->device position copy on a step that prints nothing."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

LIQUID = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
group low id <= 24
velocity all create 1.5 87287 loop geom
pair_style lj/cut 1.8
pair_coeff 1 1 1.0 1.0 1.8
pair_modify tail yes
neigh_modify delay 0 every 1 check yes
{fix}
thermo_style custom step temp pe press vol lx ly lz ecouple econserve
thermo 5
run 15
"""
FIXES = ["fix 1 all npt temp 1.2 1.2 0.5 iso 1.0 1.0 0.3",
         "fix 1 all nph aniso 2.0 2.0 0.3 dilate low pchain 2"]


@pytest.mark.parametrize("fix", FIXES, ids=["npt-iso", "nph-aniso"])
def test_cuda_equals_cpu(tmp_path, fix):
    path = tmp_path / "in.case"
    path.write_text(LIQUID.format(fix=fix))
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.box.lo, cpu.box.lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)


def test_npt_steps_move_nothing_between_host_and_device(tmp_path, monkeypatch):
    """No host<->device copy at all on a step that prints nothing: the chains, the pressure
    (virial copied on the device), the box dilation and the rebuild check stay there."""
    from mdgpu import simulation
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import Transfers
    path = tmp_path / "in.case"
    path.write_text(LIQUID.format(fix=FIXES[0]).replace("thermo 5", "thermo 10").replace("run 15", "run 14"))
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
