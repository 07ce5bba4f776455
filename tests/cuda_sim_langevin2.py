"""cuda backend under the CUDA simulator with fix langevin's scale, tally and gjf keywords, against
the cpu backend (run by test_cuda_simulator.py in a subprocess with NUMBA_ENABLE_CUDASIM=1).
32 atoms of two types, 8 steps; the kernels' launches on a quiet step counted."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

BASE = """units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.5 8812
mass 1 1.0
mass 2 2.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 20 check no
{fix}
thermo_style custom step temp pe etotal press ecouple econserve f_2
thermo 4
"""
CASES = {
    "scale_tally": "fix 1 all nve\nfix 2 all langevin 1.2 1.2 0.5 48279 scale 2 3.0 tally yes",
    "gjf_vfull_tally_zero": "fix 2 all langevin 1.2 1.2 0.5 48279 gjf vfull tally yes zero yes\nfix 1 all nve",
    "gjf_vhalf": "fix 2 all langevin 1.2 1.5 0.5 48279 gjf vhalf scale 1 0.5\nfix 1 all nve",
}
PLAIN = "fix 1 all nve\nfix 2 all langevin 1.2 1.2 0.5 48279"
# launches on a step that neither rebuilds nor prints: fix nve + forces 3, plain langevin 2
# (draw, forces); a tally adds the end kernel and its sum (partial, one block), gjf its start
# and end kernels, zero yes its mean (partial, one block, shift)
LAUNCHES = {"plain": 3 + 2, "scale_tally": 3 + 2 + 3, "gjf_vfull_tally_zero": 3 + 1 + 2 + 3 + 1 + 2,
            "gjf_vhalf": 3 + 1 + 2 + 1}


@pytest.mark.parametrize("name", sorted(CASES))
def test_langevin_keywords_equal_cpu(name):
    """Rows (ecouple, econserve, f_2 included), positions and velocities after 8 steps: the
    simulator runs float64, so only summation order differs from the cpu backend."""
    text = BASE.format(fix=CASES[name]) + "run 8\n"
    runs = [mdgpu.Simulation.from_string(text, backend=b) for b in ("cpu", "cuda")]
    for key in ("Temp", "TotEng", "Press", "Ecouple", "Econserve", "f_2"):
        np.testing.assert_allclose(runs[1].thermo[key], runs[0].thermo[key], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(runs[1].velocities, runs[0].velocities, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(runs[1].positions, runs[0].positions, rtol=1e-10, atol=1e-12)
    assert (runs[0].thermo["f_2"][-1] != 0.0) == ("tally" in name)


@pytest.mark.parametrize("name", sorted(LAUNCHES))
def test_langevin_keyword_launches_per_quiet_step(name):
    sim = mdgpu.Simulation.from_string(BASE.format(fix=CASES.get(name, PLAIN)), backend="cuda")
    be = sim.backend
    logs = []

    def cb(s):
        logs.append(list(be.launch_log))
        be.launch_log.clear()
    be.launch_log = []
    sim.run(3, every=1, callback=cb)
    sim.close()
    assert len(logs[1]) == LAUNCHES[name], logs[1]
