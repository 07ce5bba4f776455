"""Thermostats through a temperature compute with a velocity bias (fix_modify ID temp CID)
against LAMMPS (the lammps module, same process): fix nvt, temp/rescale, temp/csvr and
temp/berendsen with compute temp/deform on a shearing prism (xy erate, remap v), nph +
temp/berendsen with temp/com, and fix langevin with temp/partial, temp/com (zero yes),
temp/deform and temp/region (LAMMPS's FixLangevin BIAS path: drag on v - b, no kick on a
component whose thermal velocity is 0); printed rows equal LAMMPS's. LAMMPS's fix_modify
refusals of temp/berendsen and temp/csvr as one-liners. The cuda backend's cases are in
cuda_sim_biasdeform.py (run by test_cuda_simulator.py)."""
import numpy as np
import pytest

import mdgpu
from conftest import lammps_by_id, lammps_run, write
from test_triclinic import thermo_rows

# 256 atoms; thermo_modify after thermo_style (thermo_style resets it), so the thermo
# temperature and the pressure's kinetic part both come from the biased compute
BASE = """
units lj
lattice fcc 0.8442
region box {region} 0 4 0 4 0 4{tilts}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
"""
PRISM = dict(region="prism", tilts=" 0 0 0")
BLOCK = dict(region="block", tilts="")
SHEAR = "fix d all deform 1 xy erate 0.05 remap v\ncompute tb all temp/deform\n"
TAIL = """fix_modify 1 temp tb
thermo_style custom step temp pe etotal press {extra}
thermo_modify temp tb
thermo 5
run 40
"""
CASES = {
    "nvt_deform": (PRISM, SHEAR + "fix 1 all nvt temp 1.0 1.0 0.5\n", "pxy xy"),
    "rescale_deform": (PRISM, SHEAR + "fix 0 all nve\nfix 1 all temp/rescale 1 1.2 1.2 0.02 1.0\n", "pxy xy"),
    "csvr_deform": (PRISM, SHEAR + "fix 0 all nve\nfix 1 all temp/csvr 1.2 1.2 0.1 4321\n", "pxy xy f_1"),
    "berendsen_deform": (PRISM, SHEAR + "fix 0 all nve\nfix 1 all temp/berendsen 1.2 1.2 0.1\n", "pxy xy f_1"),
    "nph_berendsen_com": (BLOCK, "velocity all set 0.3 0.0 0.0 sum yes\ncompute tb all temp/com\n"
                          "fix 0 all nph iso 1.0 1.0 1.0\nfix 1 all temp/berendsen 1.2 1.2 0.1\n", "vol f_1"),
    "langevin_partial": (BLOCK, "compute tb all temp/partial 0 1 1\nfix 0 all nve\n"
                         "fix 1 all langevin 1.2 1.2 0.5 48279\n", "pyy"),
    "langevin_com": (BLOCK, "velocity all set 0.5 0.0 0.0 sum yes\ncompute tb all temp/com\nfix 0 all nve\n"
                     "fix 1 all langevin 1.2 1.2 0.5 48279 zero yes\n", "pxx"),
    "langevin_deform": (PRISM, SHEAR + "fix 0 all nve\nfix 1 all langevin 1.2 1.2 0.5 48279\n", "pxy xy"),
    "langevin_ramp": (BLOCK, "velocity all ramp vx 0.0 0.5 y 0.0 4.0 sum yes\n"
                      "compute tb all temp/ramp vx 0.0 0.5 y 0.0 4.0\nfix 0 all nve\n"
                      "fix 1 all langevin 1.2 1.2 0.5 48279\n", "pxy"),
    "langevin_region": (BLOCK, "region half block 0 2 INF INF INF INF\ncompute tb all temp/region half\n"
                        "fix 0 all nve\nfix 1 all langevin 1.2 1.2 0.5 48279\n", "pxx"),
}


def _both(tmp_path, text, backend="cpu"):
    path = write(tmp_path, text)
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    sim = mdgpu.Simulation.from_lammps(path, backend=backend, log=str(tmp_path / "log.mdgpu"))
    sim.close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    return ref, ours, lmp, sim


@pytest.mark.parametrize("name", sorted(CASES))
def test_rows_match_lammps(tmp_path, name):
    box, fixes, extra = CASES[name]
    ref, ours, lmp, sim = _both(tmp_path, BASE.format(**box) + fixes + TAIL.format(extra=extra))
    assert len(ref) == len(ours) == 9
    assert ours == ref
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-8)
    lmp.close()


def test_langevin_bias_on_reference_backend(tmp_path):
    box, fixes, extra = CASES["langevin_com"]
    text = (BASE.format(**box) + fixes + TAIL.format(extra=extra)).replace("0 4 0 4 0 4", "0 3 0 3 0 3")
    ref, ours, lmp, _ = _both(tmp_path, text.replace("run 40", "run 10"), "reference")  # 108 atoms
    assert len(ref) == 3
    assert ours == ref
    lmp.close()


def test_bias_changes_the_dynamics(tmp_path):
    """The langevin rows with temp/partial differ from those without fix_modify (the bias acts)."""
    box, fixes, extra = CASES["langevin_partial"]
    text = BASE.format(**box) + fixes + TAIL.format(extra=extra)
    ref, _, lmp, _ = _both(tmp_path, text.replace("fix_modify 1 temp tb\n", ""))
    biased, _, lmp2, _ = _both(tmp_path, text)
    assert ref[0] != biased[0] or ref[-1] != biased[-1]
    assert ref[-1].split()[2] != biased[-1].split()[2]  # pe
    lmp.close()
    lmp2.close()


REFUSALS = [
    ("fix 1 all temp/berendsen 1 1 0.1\nfix_modify 1 temp nope", "Could not find fix_modify temperature compute nope"),
    ("compute p all pe\nfix 1 all temp/berendsen 1 1 0.1\nfix_modify 1 temp p",
     "Fix_modify temperature compute p does not compute temperature"),
    ("fix 1 all temp/csvr 1 1 0.1 4321\nfix_modify 1 temp nope", "Could not find fix_modify temperature ID nope"),
    ("compute p all pe\nfix 1 all temp/csvr 1 1 0.1 4321\nfix_modify 1 temp p",
     "Fix_modify temperature ID p does not compute temperature"),
]


@pytest.mark.parametrize("tail,msg", REFUSALS, ids=[r[1][:40] for r in REFUSALS])
def test_refusals_are_lammps_one_liners(tmp_path, tail, msg):
    text = BASE.format(**BLOCK) + tail + "\n"
    with pytest.raises(Exception) as lerr:
        lammps_run(text)
    assert msg in str(lerr.value)
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    assert str(err.value).endswith(msg)
