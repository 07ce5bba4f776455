"""``dimension 2`` against LAMMPS (the lammps module, same process): atom creation, velocities,
step 0 forces/energy/pressure, 100 steps of printed rows, 2-D refusals, dumps and data files;
and the three backends' forces in 2-D (no images along z)."""
import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

import mdgpu

# z extent 1 is shorter than the cutoff: periodic images along z would add forces.
LIQUID = """
units lj
dimension 2
region box block 0 12 0 12 -0.5 0.5 units box
create_box 2 box
create_atoms 1 random 50 4321 NULL overlap 1.0 maxtry 100 units box
create_atoms 2 random 20 8765 NULL overlap 1.0 maxtry 100 units box
mass 1 1.0
mass 2 1.5
velocity all create 1.2 87287 loop geom rot yes
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
pair_coeff 2 2 0.8 1.1
neighbor 0.3 bin
"""
THERMO = "thermo_style custom step temp pe ke etotal press pxx pyy pzz pxy pxz pyz vol density atoms lz\n"


def test_create_atoms_random_puts_atoms_in_the_plane_like_lammps(tmp_path):
    lmp = lammps_run(LIQUID)
    sim = mdgpu_run(tmp_path, LIQUID)
    x_ref = lammps_by_id(lmp, "x")
    assert len(x_ref) == 70 and (x_ref[:, 2] == 0.0).all()
    np.testing.assert_array_equal(sim.positions, x_ref)


@pytest.mark.parametrize("loop", ["all", "local", "geom"])
@pytest.mark.parametrize("options", ["mom yes rot no", "mom no rot no", "mom yes rot yes dist gaussian"])
def test_velocity_create_2d_matches_lammps(tmp_path, loop, options):
    text = LIQUID.replace("velocity all create 1.2 87287 loop geom rot yes",
                          f"velocity all create 1.7 4928459 loop {loop} {options}")
    lmp = lammps_run(text)
    v_ref = lammps_by_id(lmp, "v")
    assert (v_ref[:, 2] == 0.0).all() and np.abs(v_ref).max() > 0.5
    sim = mdgpu_run(tmp_path, text)
    np.testing.assert_allclose(sim.velocities, v_ref, rtol=0, atol=1e-13)


@pytest.mark.parametrize("backend", ["cpu", "reference"])
def test_step0_forces_energy_pressure_match_lammps(tmp_path, backend):
    text = LIQUID + THERMO + "run 0\n"
    lmp = lammps_run(text)
    f_ref = lammps_by_id(lmp, "f")
    sim = mdgpu_run(tmp_path, text, backend=backend)
    assert np.abs(f_ref[:, :2]).max() > 1.0
    np.testing.assert_allclose(sim.forces, f_ref, rtol=0, atol=1e-10 * np.abs(f_ref).max())
    for key, col in (("pe", "PotEng"), ("press", "Press"), ("pxx", "Pxx"), ("pyy", "Pyy"), ("pxy", "Pxy"),
                     ("temp", "Temp"), ("ke", "KinEng"), ("vol", "Volume"), ("density", "Density")):
        assert sim.thermo[col][0] == pytest.approx(lmp.get_thermo(key), rel=1e-10), key
    for col in ("Pzz", "Pxz", "Pyz"):
        assert sim.thermo[col][0] == 0.0 == lmp.get_thermo(col.lower())
    assert sim.thermo["Volume"][0] == 144.0  # the area


def test_nve_liquid_100_steps_rows_equal_lammps(tmp_path):
    text = LIQUID + THERMO + "thermo 10\nfix 1 all nve\nrun 100\n"
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    ref = _thermo_rows(open(lmp_log).read())
    assert len(ref) == 12
    assert _thermo_rows(ours.read_text()) == ref


def test_reference_and_cpu_forces_agree_in_2d(tmp_path):
    text = LIQUID + "fix 1 all nve\nthermo_style custom step pe press\nrun 30\n"
    ref = mdgpu_run(tmp_path, text, backend="reference")
    cpu = mdgpu_run(tmp_path, text, backend="cpu")
    scale = np.abs(ref.forces).max()
    assert scale > 1.0
    assert np.abs(cpu.forces - ref.forces).max() <= 1e-12 * scale
    assert (cpu.forces[:, 2] == 0.0).all() and (cpu.positions[:, 2] == 0.0).all()


def test_dump_and_data_file_round_trip_in_2d(tmp_cwd):
    text = LIQUID + "dump d all custom 5 dump.2d id x y z vx vy vz\ndump_modify d sort id\n" \
                    "fix 1 all nve\nthermo_style custom step pe press\nrun 5\nwrite_data data.2d\n"
    sim = mdgpu_run(tmp_cwd, text)
    lines = open("dump.2d").read().splitlines()
    k = lines.index("ITEM: BOX BOUNDS pp pp pp", 10)
    assert lines[k + 3] == f"{-0.5:-1.16e} {0.5:-1.16e}"
    frame = np.loadtxt(lines[k + 5:k + 5 + 70])
    np.testing.assert_allclose(frame[:, 1:4], sim.positions, rtol=1e-5)
    assert (frame[:, 3] == 0.0).all() and (frame[:, 6] == 0.0).all()
    back = write(tmp_cwd, "units lj\ndimension 2\npair_style lj/cut 2.5\nread_data data.2d\n"
                          "thermo_style custom step pe press\nrun 0\n", "in.back")
    lmp = lammps_run(open(back).read())
    again = mdgpu.Simulation.from_lammps(back, backend="cpu")
    assert again.state.box.dimension == 2
    np.testing.assert_array_equal(again.positions, sim.positions)
    np.testing.assert_array_equal(again.velocities, sim.velocities)
    assert again.thermo["Press"][0] == pytest.approx(lmp.get_thermo("press"), rel=1e-10)


def _lammps_error(text):
    with pytest.raises(Exception) as err:
        lammps_run(text)
    return str(err.value)


@pytest.mark.parametrize("text,message", [
    ("region b block 0 4 0 4 -1 1 units box\ncreate_box 1 b\ndimension 2\n",
     "Dimension command after simulation box is defined"),
    ("dimension 4\n", "Invalid dimension argument: 4"),
    ("dimension 2 3\n", "Dimension command expects exactly 1 argument"),
    ("dimension 2\nboundary p p f\nregion b block 0 4 0 4 -1 1 units box\ncreate_box 1 b\n",
     "Cannot run 2d simulation with nonperiodic Z dimension"),
    ("dimension 2\nregion b block 0 4 0 4 0.1 1 units box\ncreate_box 1 b\n",
     "Create_box region zlo/zhi for 2d simulation must straddle 0.0"),
    ("dimension 2\nregion b block 0 4 0 4 -1 1 units box\ncreate_box 1 b\ncreate_atoms 1 single 1 1 0.5 units box\n",
     "Create_atoms single for 2d simulation requires z coord = 0.0"),
    ("dimension 2\nregion b block 0 4 0 4 -1 1 units box\ncreate_box 1 b\ncreate_atoms 1 single 1 1 0 units box\n"
     "mass 1 1.0\npair_style lj/cut 2.5\npair_coeff 1 1 1 1\npair_modify tail yes\nrun 0\n",
     "Cannot use pair tail corrections with 2d simulations"),
    ("dimension 2\nregion b block 0 4 0 4 -1 1 units box\ncreate_box 1 b\ncreate_atoms 1 single 1 1 0 units box\n"
     "mass 1 1.0\nvelocity all set 1 1 1 units box\n", "Cannot set non-zero z velocity for 2d simulation"),
    ("dimension 2\nregion b block 0 4 0 4 -1 1 units box\ncreate_box 1 b\ncreate_atoms 1 single 1 1 0 units box\n"
     "mass 1 1.0\nvelocity all ramp vz 0 1 x 0 4 units box\n", "Velocity ramp in z for a 2d problem"),
])
def test_2d_refusals_like_lammps(tmp_path, text, message):
    assert message in _lammps_error(text)
    assert script_error(write(tmp_path, text)).endswith(message)


@pytest.mark.parametrize("zlo,z,message", [("0.5 1.5", "0.0", "Read_data zlo/zhi for 2d simulation must straddle 0.0"),
                                           ("-0.5 0.5", "0.25", "Read_data atom z coord is non-zero for 2d simulation")])
def test_read_data_2d_refusals_like_lammps(tmp_path, zlo, z, message):
    data = tmp_path / "data.bad"
    data.write_text(f"test\n\n2 atoms\n1 atom types\n\n0 10 xlo xhi\n0 10 ylo yhi\n{zlo} zlo zhi\n\nMasses\n\n1 1.0\n\n"
                    f"Atoms # atomic\n\n1 1 1.0 1.0 0.0\n2 1 2.0 2.5 {z}\n")
    text = f"dimension 2\nread_data {data}\n"
    assert message in _lammps_error(text)
    assert script_error(write(tmp_path, text)).endswith(message)


def test_velocity_loop_local_after_a_2d_sort_matches_lammps(tmp_path):
    """Loop local after the set-up sort of a 2-D run walks LAMMPS's storage order."""
    text = LIQUID.replace("velocity all create 1.2 87287 loop geom rot yes", "") + \
        "thermo_style custom step pe\nrun 0\nvelocity all create 1.3 5511 loop local\n"
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-13)
