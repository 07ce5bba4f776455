"""c_ID[*] / f_ID[n*m] / v_name[*m] wildcards in the averaging fixes (LAMMPS's
utils::expand_args: ave/time scalar and vector mode, ave/correlate, ave/histo, ave/atom through
a dump, ave/chunk) against LAMMPS (the lammps module, same process): every output file and the
printed thermo rows equal LAMMPS's; LAMMPS's refusals (bounds, unexpandable words, upper bound
of a vector-style variable) as the same one-line errors."""
import pytest

from conftest import script_error, write
from test_averages import _run_both

HEAD = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
neighbor 0.3 bin
fix 1 all nve
compute myRDF all rdf 20 cutoff 2.5
compute t all temp
compute st all stress/atom NULL
compute ke all ke/atom
compute ch all chunk/atom bin/1d x lower 0.25 units reduced
variable vv vector [1.5,2.5,3.5]
"""
BODY = """
fix a1 all ave/time 10 2 20 c_myRDF[*] file rdf.txt mode vector
fix a2 all ave/time 5 1 5 c_t[*] c_t[2*4] v_vv[*2] file t.txt off 7
fix a3 all ave/time 10 1 10 c_myRDF[2*] file rdf2.txt mode vector ave running
fix a4 all ave/time 10 1 10 f_a2[*3] f_a2[5*] file fix.txt
fix a5 all ave/correlate 5 2 10 c_t[4*] file corr.txt
fix a6 all ave/histo 10 1 10 -5 200 5 c_t[*] file h1.txt
fix a7 all ave/histo 10 1 10 0 3 5 c_myRDF[2*3] mode vector file h2.txt
fix a8 all ave/atom 5 2 10 c_st[*3]
fix a9 all ave/chunk 10 1 10 ch c_st[2*4] c_ke file chunk.txt
dump d all custom 10 atoms.txt id f_a8[*]
dump_modify d sort id format float %.10g
thermo_style custom step temp c_t[*] f_a2[2*3]
thermo 10
run 40
"""
FILES = ("rdf.txt", "t.txt", "rdf2.txt", "fix.txt", "corr.txt", "h1.txt", "h2.txt", "chunk.txt", "atoms.txt")


def test_wildcard_outputs_equal_lammps(tmp_path, monkeypatch):
    ref, ours = _run_both(tmp_path, monkeypatch, HEAD + BODY)
    assert len(ref) == 6 and ours == ref
    for name in FILES:
        lmp = (tmp_path / "lammps" / name).read_text()
        assert lmp.count("\n") > 4, name
        got = (tmp_path / "mdgpu" / name).read_text()
        if name.startswith("h"):  # min/max printed with 17 digits
            a, b = lmp.splitlines(), got.splitlines()
            assert len(a) == len(b)
            for x, y in zip(a, b):
                if x.startswith("#") or len(x.split()) != 6:
                    assert x == y
                else:
                    wx, wy = x.split(), y.split()
                    assert wx[:4] == wy[:4]
                    assert all(abs(float(p) - float(q)) <= 1e-12 * max(1.0, abs(float(p)))
                               for p, q in zip(wx[4:], wy[4:])), (x, y)
        else:
            assert got == lmp, name
    header = (tmp_path / "mdgpu" / "rdf.txt").read_text().splitlines()[2]
    assert header == "# Row c_myRDF[1] c_myRDF[2] c_myRDF[3]"


@pytest.mark.parametrize("line,message", [
    ("fix 2 all ave/time 10 1 10 c_t[2*9]", "Numeric index 9 is out of bounds (1-6)"),
    ("fix 2 all ave/time 10 1 10 c_t[4*2]", "Numeric index 4 is out of bounds (1-2)"),
    ("fix 2 all ave/time 10 1 10 c_t[0*3]", "Invalid range string: 0*3"),
    ("fix 2 all ave/time 10 1 10 c_nope[*]", "Invalid fix ave/time argument: c_nope[*]"),
    ("fix 2 all ave/time 10 1 10 c_myRDF[*]", "Invalid fix ave/time argument: c_myRDF[*]"),
    ("fix 2 all ave/time 10 1 10 c_t[*] off 7", "Invalid fix ave/time off column: 7"),
    ("fix 2 all ave/time 10 1 10 v_vv[*]", "Upper bound required to expand vector style variable vv"),
    ("fix 2 all ave/atom 10 1 10 c_ke[*]", "Invalid fix ave/atom argument: c_ke[*]"),
    ("fix 2 all ave/chunk 10 1 10 ch c_ke[*]", "Unknown fix ave/chunk data value: c_ke[*]"),
    ("fix 2 all ave/chunk 10 1 10 ch c_st[2*7]", "Numeric index 7 is out of bounds (1-6)"),
    ("fix 2 all vector 10 c_t[*]", "Invalid fix vector argument: c_t[*]"),
])
def test_wildcard_refusals_as_lammps(tmp_path, line, message):
    """The messages are LAMMPS's (checked with lmp on the same lines)."""
    path = write(tmp_path, HEAD + line + "\nrun 0\n")
    assert script_error(path).endswith(f":20: fix: {message}")
