"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py with
NUMBA_ENABLE_CUDASIM=1): neigh_modify exclude type against the cpu backend (the excluded pairs
leave the device list and kernels through the pair tables), and the refusal of fix
wall/reflect/stochastic on cuda. 32 atoms, 10 steps: the simulator runs each thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

MIX = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 3 box
create_atoms 1 box
set type 1 type/fraction 2 0.4 1234
set type 1 type/fraction 3 0.4 4321
mass * 1.0
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
pair_coeff 2 3 0.7 1.1 2.2
{exclude}
fix 1 all nve
thermo_style custom step temp pe etotal press pxy
thermo 5
run 10
"""


def test_exclude_cuda_equals_cpu(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(MIX.format(exclude="neigh_modify exclude type 2 3 exclude type 1 1"))
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    # not vacuous: the exclusion changes the energy
    path.write_text(MIX.format(exclude="").replace("run 10", "run 0"))
    bare = mdgpu.Simulation.from_lammps(str(path), backend="cpu")
    assert abs(bare.thermo["PotEng"][0] - cpu.thermo["PotEng"][0]) > 1e-2


def test_stochastic_wall_refused_on_cuda(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(MIX.format(exclude="").replace("units lj\n", "units lj\nboundary p f p\n").replace(
        "fix 1 all nve", "fix 1 all nve\nfix 2 all wall/reflect/stochastic diffusive 5 ylo EDGE 1.0 0 0 0"))
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(str(path), backend="cuda")
    assert str(err.value).endswith("run: fix wall/reflect/stochastic on the cuda backend is not supported by mdgpu")
