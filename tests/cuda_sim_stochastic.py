"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py with
NUMBA_ENABLE_CUDASIM=1): neigh_modify exclude type against the cpu backend (the excluded pairs
leave the device list and kernels through the pair tables), and fix wall/reflect/stochastic
(the device's serial walk of the RanMars stream) against cpu. 32 atoms, 10 steps: the simulator runs each thread as Python."""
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


# A hot 32-atom gas between stochastic walls in y and z (one wall per model), x periodic.
WALLS = MIX.format(exclude="").replace("units lj\n", "units lj\nboundary p f f\n").replace(
    "velocity all create 1.2", "velocity all create 4.0").replace("fix 1 all nve", """fix 1 all nve
fix 2 all wall/reflect/stochastic diffusive 5 ylo EDGE 1.0 0 0 0 yhi EDGE 2.0 0.5 0 0
fix 3 all wall/reflect/stochastic maxwell 77 zlo EDGE 1.5 0.2 0.1 0 0.5
fix 4 all wall/reflect/stochastic ccl 345 zhi EDGE 1.0 0.3 0 0 0.4 0.6 0.8""")


def test_stochastic_walls_cuda_equal_cpu(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(WALLS)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)
    # not vacuous: specular walls at the same faces end elsewhere
    path.write_text(WALLS.replace("fix 2 all wall/reflect/stochastic diffusive 5 ylo EDGE 1.0 0 0 0 yhi EDGE 2.0 0.5 0 0",
                                  "fix 2 all wall/reflect ylo EDGE yhi EDGE"))
    spec = mdgpu.Simulation.from_lammps(str(path), backend="cpu")
    assert np.abs(spec.velocities - cpu.velocities).max() > 1e-3


def test_stochastic_wall_error_stops_the_run_on_cuda(tmp_path):
    """A zero wall temperature: the device kernel reports the Rayleigh refusal at the hit."""
    path = tmp_path / "in.case"
    path.write_text(WALLS.replace("ylo EDGE 1.0 0 0 0", "ylo EDGE 0.0 0 0 0"))
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(str(path), backend="cuda")
    assert str(err.value).endswith("run: Invalid Rayleigh parameter")
