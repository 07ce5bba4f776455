"""fix property/atom values on the cuda backend under the CUDA simulator (run by
test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1): the values stay on the host, and the
device's own storage reorder (every 10th build; a build every step here) must reach them at
the next sync, so a dump of id + values, and a variable of them, equal the cpu backend's."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

CASE = """
units lj
region box block 0 7 0 7 0 7 units box
create_box 1 box
create_atoms 1 random 32 4567 NULL overlap 1.1 maxtry 200
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify every 1 delay 0 check no
fix p all property/atom d_w i_flag
variable w atom 0.25*id
set group all d_w v_w
set atom 3*9 i_flag 7
variable s atom d_w*2+i_flag
compute ss all reduce sum v_s
fix 1 all nve
thermo_style custom step temp pe c_ss
thermo 11
dump 1 all custom 11 DUMP id i_flag d_w v_s
dump_modify 1 sort id
run 22
"""


def _run(tmp_path, backend):
    path = tmp_path / f"in.{backend}"
    path.write_text(CASE.replace("DUMP", str(tmp_path / f"{backend}.dump")))
    return mdgpu.Simulation.from_lammps(str(path), backend=backend)


def test_values_follow_device_reorders(tmp_path):
    cpu, gpu = _run(tmp_path, "cpu"), _run(tmp_path, "cuda")
    assert gpu.stats.builds >= 20  # two device reorders (every 10th build) before the last sync
    assert not np.array_equal(gpu.state.ids, np.sort(gpu.state.ids))  # random atoms: the reorder moved them
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    assert (tmp_path / "cuda.dump").read_text() == (tmp_path / "cpu.dump").read_text()
    order = np.argsort(gpu.state.ids)
    np.testing.assert_array_equal(gpu.state.custom["d_w"][order], 0.25 * np.arange(1, 33))
