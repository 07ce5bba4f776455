"""lattice styles and keywords against LAMMPS: spacings, and create_atoms positions, types
and IDs bit for bit (LAMMPS's lattice2box operation order)."""
import numpy as np
import pytest

from mdgpu.lammps.lattice import Lattice
from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write

CASES = [
    "lattice fcc 0.8442 orient x 1 1 0 orient y -1 1 0 orient z 0 0 1\nregion b block 0 3 0 3 0 3\n",
    "lattice fcc 0.8442 orient x 1 1 1 orient y -1 1 0 orient z -1 -1 2 origin 0.1 0.2 0.3\n"
    "region b block 0 2 0 2 0 2\n",
    "lattice hcp 0.9\nregion b block 0 3 0 2 0 2\n",
    "lattice diamond 0.5 spacing 1 1.5 1\nregion b block 0 2.5 0 2 0 2\n",
    "lattice custom 0.7 a1 1 0 0 a2 0.5 0.8 0 a3 0 0 1.2 basis 0 0 0 basis 0.3 0.4 0.5\n"
    "region b block 0 3 0 3 0 3\n",
    "lattice bcc 0.9 orient x 1 0 0 orient y 0 1 1 orient z 0 -1 1\nregion b block 0.3 3.1 0 2 0 2\n",
]


@pytest.mark.parametrize("lattice", CASES)
def test_create_atoms_on_lattice_matches_lammps_bit_for_bit(tmp_path, lattice):
    text = "units lj\n" + lattice + "create_box 2 b\ncreate_atoms 1 box basis 2 2\nmass * 1\n" \
        "region s sphere 2 2 2 1.3\ncreate_atoms 2 region s\n"
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text, backend="reference")
    order = np.argsort(sim.state.ids)
    assert np.array_equal(lammps_by_id(lmp, "id"), sim.state.ids[order])
    assert np.array_equal(lammps_by_id(lmp, "x"), sim.state.x[order])
    assert np.array_equal(lammps_by_id(lmp, "type"), sim.state.types[order])
    lat = sim.script_runner.commands.lattice
    assert [lat.xlattice, lat.ylattice, lat.zlattice] == \
        [lmp.extract_global(k) for k in ("xlattice", "ylattice", "zlattice")]


@pytest.mark.parametrize("units,dim,args", [
    ("lj", 2, "hex 0.8 orient x 1 0 0 orient y 0 1 0"),
    ("lj", 2, "sq2 0.7 origin 0.25 0.5 0"),
    ("real", 3, "fcc 4.05 orient x 1 1 0 orient y -1 1 0 orient z 0 0 1"),
    ("metal", 3, "sc 2.5 spacing 1 2 3"),
])
def test_spacings_in_2d_and_other_units_match_lammps(units, dim, args):
    # the units and dimension commands belong to other work: the Lattice is built directly
    zs = "-0.5 0.5" if dim == 2 else "0 3"
    lmp = lammps_run(f"units {units}\ndimension {dim}\nlattice {args}\n"
                     f"region b block 0 4 0 3 {zs}\ncreate_box 1 b\ncreate_atoms 1 box\n")
    lat = Lattice.from_args(args.split(), dimension=dim, lj=units == "lj")
    assert [lat.xlattice, lat.ylattice, lat.zlattice] == \
        [lmp.extract_global(k) for k in ("xlattice", "ylattice", "zlattice")]
    lo = np.array([0.0, 0.0, -0.5 if dim == 2 else 0.0])
    hi = np.array([4 * lat.xlattice, 3 * lat.ylattice, 0.5 if dim == 2 else 3 * lat.zlattice])
    pos, _ = lat.points_in(lo, hi)
    eps = (hi - lo) * 1e-6
    pos = pos[np.all((pos >= lo - eps) & (pos < hi - 2 * eps), axis=1)]
    assert np.array_equal(pos, lammps_by_id(lmp, "x"))


def test_default_lattice_none_one_like_lammps(tmp_path):
    """No lattice command: lattice units mean 1.0, as LAMMPS's default lattice none 1.0."""
    text = ("units lj\nregion b block 0 2 0 2 0 2\ncreate_box 1 b\ncreate_atoms 1 single 0.5 0.5 0.5\n"
            "mass 1 1\ndisplace_atoms all move 0.1 0 0\nlattice none 2.0\ncreate_atoms 1 single 0.25 0.25 0.25\n")
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text, backend="reference")
    assert np.array_equal(lammps_by_id(lmp, "x"), sim.positions)
    assert sim.positions.tolist() == [[0.6, 0.5, 0.5], [0.5, 0.5, 0.5]]


@pytest.mark.parametrize("extra,reason", [
    ("lattice none 2.0\nregion b block 0 2 0 2 0 2\ncreate_box 1 b\ncreate_atoms 1 box\n",
     "create_atoms: cannot create atoms with an undefined lattice (lattice none)"),
    ("lattice fcc 0.8 orient x 1 1 0 orient y 1 1 0 orient z 0 0 1\n",
     "lattice: lattice orient vectors are not orthogonal"),
    ("lattice fcc 0.8 orient x 1 0 0 orient y 0 1 0 orient z 0 0 -1\n",
     "lattice: lattice orient vectors are not right-handed"),
    ("lattice custom 0.8 a1 1 0 0 a2 2 0 0 basis 0 0 0\n", "lattice: lattice primitive vectors are collinear"),
    ("lattice custom 0.8\n", "lattice: the lattice has no basis atoms (lattice custom needs basis keywords)"),
    ("lattice fcc 0.8 basis 0 0 0\n", "lattice: lattice keyword basis is only allowed with style custom"),
    ("lattice fcc 0.8 origin 0 0 1\n", "lattice: lattice origin must be in [0, 1), got 1"),
    ("lattice fcc 0.8 spacing 1 0 1\n", "lattice: lattice spacings must be positive"),
    ("lattice hex 0.8\n", "lattice: lattice style hex is incompatible with a 3-d simulation"),
    ("lattice fcc -1\n", "lattice: lattice fcc scale must be positive, got -1"),
])
def test_lattice_refusals(tmp_path, extra, reason):
    path = write(tmp_path, "units lj\n" + extra)
    assert script_error(path) == f"{path}:{extra.count(chr(10)) + 1}: {reason}"


def test_lattice_refusals_lammps_shares(tmp_path):
    """The refusals above are LAMMPS's too (it stops on the same lines)."""
    for extra in ["lattice fcc 0.8 orient x 1 1 0 orient y 1 1 0 orient z 0 0 1\n",
                  "lattice custom 0.8\n", "lattice hex 0.8\n", "lattice fcc 0.8 basis 0 0 0\n"]:
        with pytest.raises(Exception):
            lammps_run("units lj\n" + extra)
