"""fix langevin tally yes with a velocity-bias temperature compute (fix_modify ID temp CID)
against LAMMPS in the same process: the printed thermo rows (c_ID, f_ID, ecouple, econserve)
digit for digit and the final state. The KAPPA example's idea on 256 atoms: two slabs
thermostatted through compute temp/region, each langevin acting on the whole group; plus
temp/partial and temp/com biases, and gjf's refusal."""
import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, mdgpu_run, write

BASE = """
units lj
lattice fcc 0.6
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.35 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1
{body}
run 50
"""

REGIONS = """
region hot block INF INF INF INF 0 1
region cold block INF INF INF INF 2 3
compute Thot all temp/region hot
compute Tcold all temp/region cold
fix 1 all nve
fix hot all langevin 1.7 1.7 1.0 59804 tally yes
fix cold all langevin 1.0 1.0 1.0 287859 tally yes{zero}
fix_modify hot temp Thot
fix_modify cold temp Tcold
thermo_style custom step temp c_Thot c_Tcold f_hot f_cold ecouple econserve
thermo 10
"""

OTHER = """
compute tb all temp/{style}
fix 1 all nve
fix lg all langevin 1.2 1.4 0.5 48279 tally yes{zero}
fix_modify lg temp tb
thermo_style custom step temp c_tb f_lg ecouple econserve pe
thermo 10
"""


def rows(log):
    out, on = [], False
    for line in open(log).read().splitlines():
        if line.lstrip().startswith("Step"):
            on = True
        elif line.startswith("Loop time"):
            on = False
        if on:
            out.append(line)
    return out


def check(tmp_path, body, backend, fixes):
    text = BASE.format(body=body)
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    sim = mdgpu_run(tmp_path, text, backend=backend, log=str(tmp_path / "log.mdgpu"))
    sim.close()
    ref, ours = rows(tmp_path / "log.lammps"), rows(tmp_path / "log.mdgpu")
    assert len(ref) == 7
    assert ours == ref
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-11)
    # the same image: the reference backend wraps every step, LAMMPS only at reneighbouring
    L = lmp.extract_box()[1][0] - lmp.extract_box()[0][0]
    d = sim.positions - lammps_by_id(lmp, "x")
    np.testing.assert_allclose(d - L * np.round(d / L), 0.0, rtol=0, atol=1e-11)
    for f in fixes:  # each tally is really accumulating
        assert abs(sim.thermo[f][-1]) > 1e-3, sim.thermo[f]
    ec = sim.thermo["Ecouple"]
    np.testing.assert_allclose(ec, sum(sim.thermo[f] for f in fixes), rtol=1e-12, atol=1e-12)
    return sim


# (cpu only: the reference backend wraps positions every step, so an atom just past the box's
# top face is in region hot there and not in LAMMPS; plain langevin parts the same way)
@pytest.mark.parametrize("zero", ["", " zero yes"])
def test_two_region_tallies_equal_lammps(tmp_path, zero):
    check(tmp_path, REGIONS.format(zero=zero), "cpu", ["f_hot", "f_cold"])


@pytest.mark.parametrize("style,backend", [("partial 0 1 1", "cpu"), ("com", "cpu"), ("partial 1 0 1", "reference")])
def test_partial_and_com_bias_tally_equal_lammps(tmp_path, style, backend):
    zero = " zero yes" if style == "com" else ""
    check(tmp_path, OTHER.format(style=style, zero=zero), backend, ["f_lg"])


def test_gjf_with_a_bias_compute_is_refused(tmp_path):
    body = ("compute tb all temp/com\nfix 2 all langevin 1 1 0.5 5 gjf vhalf tally yes\nfix 1 all nve\n"
            "fix_modify 2 temp tb\n")
    import mdgpu
    with pytest.raises(mdgpu.MdgpuError, match="fix langevin gjf with a temperature compute that has a velocity "
                                               "bias is not supported by mdgpu"):
        mdgpu.Simulation.from_lammps(write(tmp_path, BASE.format(body=body)), backend="cpu")
