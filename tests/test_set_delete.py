"""set and delete_atoms against LAMMPS: the same atoms changed or deleted, the same IDs and
storage order, the same log lines."""
import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write

BASE = """
units lj
lattice fcc 0.8442
region b block 0 4 0 4 0 4
create_box 3 b
create_atoms 1 box
mass * 1
pair_style lj/cut 2.5
pair_coeff * * 1 1
"""


def images(lmp):
    im = lammps_by_id(lmp, "image")
    return np.stack([(im & 1023) - 512, (im >> 10 & 1023) - 512, (im >> 20) - 512], axis=1)


def both(tmp_path, text):
    """LAMMPS's per-atom arrays by id (and its storage order of ids), then mdgpu's run."""
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    n = lmp.extract_setting("nlocal")
    ref = {k: lammps_by_id(lmp, k) for k in ("id", "type", "x", "v")}
    ref["image"] = images(lmp)
    ref["order"] = lmp.numpy.extract_atom("id")[:n].copy()
    lmp.close()  # flushes its log
    sim = mdgpu_run(tmp_path, text, backend="reference", log=str(tmp_path / "log.mdgpu"))
    return ref, sim, np.argsort(sim.state.ids)


def lines(path, prefixes):
    return [ln for ln in open(path).read().splitlines() if ln.lstrip().startswith(prefixes)]


def test_set_keywords_match_lammps(tmp_path):
    text = BASE + """
set type 1 type/fraction 2 0.3 12345 vx 0.5
set group all image NULL 1 2 vz -0.125
set atom 1*5 image 1 NULL 3
set type 1 type/ratio 3 0.25 777
set type 2 type/subset 3 17 999
region r block 0 2 0 2 0 2
set region r vy -0.25
set atom 7 z 0.05 x 0.1
fix 1 all nve
run 0
"""
    ref, sim, o = both(tmp_path, text)
    st = sim.state
    assert np.array_equal(ref["type"], st.types[o])
    assert np.array_equal(ref["image"], st.image[o])
    assert np.array_equal(ref["x"], st.x[o])
    assert np.array_equal(ref["v"], st.v[o])
    keep = ("Setting atom values", "settings made for")
    assert lines(tmp_path / "log.mdgpu", keep) == lines(tmp_path / "log.lammps", keep)


def test_set_type_ratio_after_a_run_uses_lammps_storage_order(tmp_path):
    """After a run LAMMPS has sorted its atoms: type/ratio and type/subset pick by that order."""
    text = BASE + """
velocity all create 1.0 87287 loop geom
fix 1 all nve
run 100
set type 1 type/ratio 3 0.25 777
set type 3 type/subset 2 17 999
"""
    ref, sim, o = both(tmp_path, text)
    assert np.array_equal(ref["type"], sim.state.types[o])
    assert (sim.state.types == 2).sum() == 17


@pytest.mark.parametrize("extra", [
    "delete_atoms region r\n",
    "delete_atoms region r compress no\ngroup g id 100:200\ndelete_atoms group g\n",
    "create_atoms 2 random 60 4321 NULL\ngroup new type 2\ngroup old type 1\ndelete_atoms overlap 0.6 new old\n",
    "create_atoms 2 random 80 4321 NULL\ndelete_atoms overlap 0.8 all all compress no\n",
    "velocity all create 1.0 4 loop geom\nfix 1 all nve\nrun 120\ncreate_atoms 2 random 50 99 NULL\n"
    "delete_atoms overlap 0.7 all all\nrun 10\ndelete_atoms region r\n",
])
def test_delete_atoms_matches_lammps(tmp_path, extra):
    text = BASE + "region r sphere 3 3 3 2.2 units box\n" + extra
    ref, sim, o = both(tmp_path, text)
    st = sim.state
    assert np.array_equal(ref["id"], st.ids[o])
    assert np.array_equal(ref["order"], st.ids[sim.stream_order()])
    if "run" not in extra:  # after a run positions agree to rounding only
        assert np.array_equal(ref["x"], st.x[o])
    assert lines(tmp_path / "log.mdgpu", "Deleted") == lines(tmp_path / "log.lammps", "Deleted")


@pytest.mark.parametrize("extra,reason", [
    ("set atom 1 mass 2.0\n", "set: cannot set attribute mass for atom style atomic"),
    ("set atom 1 charge 1.0\n", "set: cannot set attribute charge for atom style atomic"),
    ("set atom 1 vx v_a\n", "set: Variable name v_a for set command does not exist"),
    ("set type 1 type 4\n", "set: invalid atom type 4 in set command (1-3)"),
    ("set type 1 type/fraction 2 1.5 3\n", "set: invalid fraction 1.5 in set command (0-1)"),
    ("set type 1 type/ratio 2 0.5 0\n", "set: invalid random number seed 0 in set command"),
    ("set type 1 type/subset 2 1000 5\n", "set: set type/subset value 1000 exceeds the 256 eligible atoms"),
    ("set group nope vx 1\n", "set: could not find set group ID nope"),
    ("set mol 1 vx 1\n", "set: cannot use set mol with no molecule IDs defined (atom_style atomic)"),
    ("set atom 1 bogus 1\n", "set: unrecognized set keyword bogus"),
    ("set atom 1\n", "set: missing arguments (usage: set atom|type|group|region ID keyword values ...)"),
    ("delete_atoms group all bond yes\n", "delete_atoms: delete_atoms keyword bond is not supported by mdgpu "
                                          "(atom_style atomic has no bonds or molecules)"),
    ("delete_atoms group all condense yes\n", "delete_atoms: unknown delete_atoms option condense"),
    ("delete_atoms random fraction 0.5 yes all NULL 4\n",
     "delete_atoms: delete_atoms style random is not supported by mdgpu"),
    ("delete_atoms region nope\n", "delete_atoms: could not find delete_atoms region ID nope"),
    ("delete_atoms overlap 3.0 all all\n", "delete_atoms: delete_atoms cutoff 3 is larger than the neighbor cutoff 2.8"),
])
def test_set_delete_refusals(tmp_path, extra, reason):
    path = write(tmp_path, BASE + extra)
    assert script_error(path) == f"{path}:{BASE.count(chr(10)) + 1}: {reason}"


def test_lammps_refuses_the_same(tmp_path):
    for extra in ["set atom 1 mass 2.0\n", "set type 1 type/subset 2 1000 5\n", "delete_atoms group all bond yes\n",
                  "delete_atoms overlap 3.0 all all\n"]:
        with pytest.raises(Exception):
            lammps_run(BASE + extra)
