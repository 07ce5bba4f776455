"""neigh_modify exclude type M N | none against LAMMPS: excluded type pairs have no force,
energy or virial and are not in the neighbour list (its printed counts equal LAMMPS's);
LAMMPS's refusals as one-line errors."""
import re

import numpy as np
import pytest
from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

# A three-type fcc liquid (256 atoms).
MIX = """
units lj
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 3 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 1234
set type 1 type/fraction 3 0.3 4321
mass * 1.0
velocity all create 1.0 87287 loop geom
{before}
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
pair_coeff 2 3 0.7 1.1 2.2
{after}
fix 1 all nve
thermo_style custom step temp pe etotal press pxx pyz
thermo 10
run 50
"""

CASES = {
    "2-3": ("", "neigh_modify exclude type 2 3"),
    "two-pairs": ("", "neigh_modify exclude type 3 2 exclude type 1 1 delay 2"),
    "before-pair-style": ("neigh_modify exclude type 1 2", ""),
    "with-tail": ("", "neigh_modify exclude type 1 3\npair_modify tail yes"),
    "none-clears": ("neigh_modify exclude type 1 2", "neigh_modify exclude type 2 2 exclude none"),
}


def _stats(log_text):
    return re.findall(r"^(?:Total # of neighbors|Ave neighs/atom|Dangerous builds) = .*$", log_text, re.M)


@pytest.mark.parametrize("case", list(CASES))
def test_rows_neighbour_counts_and_forces_equal_lammps(tmp_path, case):
    before, after = CASES[case]
    text = MIX.format(before=before, after=after)
    log = str(tmp_path / "log.lammps")
    lmp = lammps_run(text, log=log)
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    ref_text, our_text = open(log).read(), ours.read_text()
    assert len(_thermo_rows(ref_text)) == 7
    assert _thermo_rows(our_text) == _thermo_rows(ref_text)
    assert len(_stats(ref_text)) == 3
    assert _stats(our_text) == _stats(ref_text)
    np.testing.assert_allclose(sim.forces, lammps_by_id(lmp, "f"), rtol=0, atol=1e-8)


def test_exclusion_changes_the_run():
    """Not vacuous: without the exclusion LAMMPS prints other energies and more neighbours."""
    ex = lammps_run(MIX.format(before="", after=CASES["2-3"][1]))
    bare = lammps_run(MIX.format(before="", after=""))
    assert abs(ex.get_thermo("pe") - bare.get_thermo("pe")) > 1e-2


def test_reference_and_cpu_agree(tmp_path):
    text = MIX.format(before="", after=CASES["two-pairs"][1]).replace("run 50", "run 10")
    text = text.replace("block 0 4 0 4 0 4", "block 0 3 0 3 0 3")
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("PotEng", "TotEng", "Press", "Pyz"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12)


REFUSALS = [
    ("neigh_modify exclude", "Illegal neigh_modify exclude command: missing argument(s)"),
    ("neigh_modify exclude type 2", "Illegal neigh_modify exclude type command: missing argument(s)"),
    ("neigh_modify exclude foo 1 2", "Unknown neigh_modify exclude keyword: foo"),
    ("neigh_modify exclude type 1*2 3", "Expected integer parameter instead of '1*2' in input script or data file"),
    ("neigh_modify exclude molecule/intra all", "Neigh_modify exclude molecule requires atom attribute molecule"),
]


@pytest.mark.parametrize("line,message", REFUSALS, ids=[r[0][20:] or "bare" for r in REFUSALS])
def test_refusals_as_lammps(tmp_cwd, line, message):
    text = MIX.format(before="", after=line)
    with pytest.raises(Exception) as lmp_err:
        lammps_run(text)
    assert message in str(lmp_err.value)
    path = write(tmp_cwd, text)
    lineno = text.splitlines().index(line) + 1
    assert script_error(path) == f"{path}:{lineno}: neigh_modify: {message}"


@pytest.mark.parametrize("pair", ["2 4", "0 1"])
def test_invalid_type_refused_at_the_run_as_lammps(tmp_cwd, pair):
    """LAMMPS takes any integers at the command and checks them when the run starts."""
    text = MIX.format(before="", after=f"neigh_modify exclude type {pair}")
    with pytest.raises(Exception) as lmp_err:
        lammps_run(text)
    assert "Invalid atom type in neighbor exclusion list" in str(lmp_err.value)
    assert script_error(write(tmp_cwd, text)).endswith("run: Invalid atom type in neighbor exclusion list")


def test_group_exclusion_not_supported(tmp_cwd):
    line = "neigh_modify exclude group all all"
    text = MIX.format(before="", after=line)
    assert script_error(write(tmp_cwd, text)).endswith(
        "neigh_modify: neigh_modify exclude group is not supported by mdgpu")


def test_coord_atom_leaves_excluded_pairs_out_as_lammps(tmp_path):
    """LAMMPS counts coordination through its neighbour list: excluded pairs are not counted."""
    extra = ("neigh_modify exclude type 2 3\ncompute c all coord/atom cutoff 2.0 group all\n"
             "compute cs all reduce sum c_c")
    text = MIX.format(before="", after=extra).replace("pe etotal press pxx pyz", "pe c_cs")
    log = str(tmp_path / "log.lammps")
    lammps_run(text, log=log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    assert _thermo_rows(ours.read_text()) == _thermo_rows(open(log).read())
    bare_log = str(tmp_path / "log.bare")
    lammps_run(text.replace("neigh_modify exclude type 2 3", ""), log=bare_log).close()
    last = [float(_thermo_rows(open(f).read())[-1].split()[-1]) for f in (log, bare_log)]
    assert last[1] - last[0] > 1.0  # not vacuous: fewer neighbours counted with the exclusion


@pytest.mark.parametrize("line,message", [
    ("compute r all rdf 20 2 3\nfix a all ave/time 10 1 10 c_r[1] mode vector",
     "run: compute rdf with neigh_modify exclude is not supported by mdgpu"),
    ("delete_atoms overlap 0.5 all all",
     "delete_atoms: delete_atoms overlap with neigh_modify exclude is not supported by mdgpu"),
])
def test_list_consumers_not_modelled_with_exclusions_refused(tmp_cwd, line, message):
    """LAMMPS leaves excluded pairs out of these commands' lists too; mdgpu refuses them."""
    text = MIX.format(before="", after="neigh_modify exclude type 2 3\n" + line)
    assert script_error(write(tmp_cwd, text)).endswith(message)
