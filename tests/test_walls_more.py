"""fix wall/region with every region shape and side mdgpu's region command makes (block,
sphere, cylinder, prism, plane; side in and out) and the morse style, fix indent cone, and fix indent
in a triclinic box, against LAMMPS (the lammps module, in the same test): the printed thermo
rows equal LAMMPS's, and the refusals are LAMMPS's one-line errors. The cuda backend runs the
same shapes under the CUDA simulator in cuda_sim_walls.py (run by test_cuda_simulator.py)."""
import re

import pytest

from conftest import lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

# an LJ gas on a simple-cubic lattice (atoms 0.9 lattice spacings or more from each wall)
GAS = """
units lj
atom_style atomic
boundary {boundary}
lattice sc 0.4
region box block -4 4 -4 4 {zbox}
create_box 1 box
{start}
create_atoms 1 region start
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
{wall}
fix 1 all nve
fix 2 all wall/region wall {style}
{more}
fix_modify 2 energy yes
thermo_style custom step temp pe etotal press f_2 f_2[1] f_2[2] f_2[3]
thermo 5
run 100
"""
WALLS = {
    "block-out": ("region start block -1.5 1.5 -1.5 1.5 -1.5 1.5 side out",
                  "region wall block -1.1 1.1 -1.1 1.1 -1.1 1.1 side out", "lj93 1.0 1.0 2.5"),
    "cylinder-in": ("region start cylinder z 0 0 2.2 -3 3",
                    "region wall cylinder z 0 0 3.2 -3.8 3.8", "lj126 1.0 1.0 2.5"),
    "cylinder-out": ("region start cylinder x 0.5 0.3 1.5 -2.5 2.5 side out",
                     "region wall cylinder x 0.5 0.3 0.8 -1.8 1.8 side out", "lj1043 1.0 1.0 2.5"),
    "prism-in": ("region start prism -2.5 2.5 -2.5 2.5 -2.5 2.5 0.5 0.4 -0.3",
                 "region wall prism -3.6 3.6 -3.6 3.6 -3.6 3.6 0.5 0.4 -0.3", "harmonic 20.0 1.0 1.2"),
    "prism-out": ("region start prism -1.5 1.5 -1.5 1.5 -1.5 1.5 0.7 0.5 -0.6 side out",
                  "region wall prism -0.8 0.8 -0.8 0.8 -0.8 0.8 0.7 0.5 -0.6 side out", "lj93 1.0 1.0 2.5"),
    "sphere-out-morse": ("region start sphere 0 0 0 2.2 side out",
                         "region wall sphere 0 0 0 1.8 side out", "morse 1.0 2.0 1.0 2.5"),
    # a tilted floor (side in) and a tilted ceiling (side out) across a slab with fixed z faces
    "planes": ("region start block INF INF INF INF -3 3", "region wall plane 0 0 -3.6 0.005 0.01 1",
               "lj93 1.0 1.0 2.5", "p p f",
               "region top plane 0 0 3.7 0 0.01 1 side out\nfix 3 all wall/region top lj126 1.0 1.0 2.5", "-5 5"),
}

# an LJ slab (bottom layer held) pressed by an indenter; a triclinic periodic box above a
# fixed z wall for the triclinic cases
SLAB = """
units lj
boundary {boundary}
lattice fcc 0.8442
{box}
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
region bottom block INF INF INF INF INF 0.6
group bottom region bottom
group mobile subtract all bottom
velocity mobile create 0.5 4928459 loop geom
fix 1 mobile nve
fix 2 bottom setforce 0.0 0.0 0.0
{vars}
fix 3 mobile indent {indent}
fix_modify 3 energy yes
thermo_style custom step temp pe etotal press f_3 f_3[1] f_3[2] f_3[3]
thermo 5
run 100
"""
ORTHO = ("p p s", "region box block 0 4 0 4 0 3\ncreate_box 1 box\ncreate_atoms 1 box")
TILTED = ("p p f", "region box prism 0 4 0 4 0 7 1.0 0.5 -0.7\nregion slab prism 0 4 0 4 0 3 1.0 0.5 -0.7\n"
          "create_box 1 box\ncreate_atoms 1 region slab")
INDENTS = {
    "cone-z-moving": (ORTHO, 'variable zl equal "2.6 - 0.5*step*dt"\nvariable zh equal "v_zl + 2.5"',
                      "30.0 cone z 2.1 1.9 0.2 1.6 v_zl v_zh units lattice"),
    "cone-x": (ORTHO, "", "30.0 cone x 2.1 2.6 0.3 1.2 1.0 3.2 units lattice"),
    "cone-side-in": (ORTHO, "", "30.0 cone z 2.0 2.0 3.3 2.0 -1.0 5.0 side in units lattice"),
    "triclinic-sphere": (TILTED, 'variable zc equal "4.3 - 0.5*step*dt"', "30.0 sphere 3.6 0.3 v_zc 1.5 units lattice"),
    "triclinic-cylinder-y": (TILTED, "", "30.0 cylinder y 3.7 3.3 1.2 units lattice"),
    "triclinic-cylinder-x": (TILTED, "", "30.0 cylinder x 3.7 3.3 1.2 units lattice"),
    "triclinic-plane": (TILTED, "", "30.0 plane z 2.7 hi units lattice"),
}


def _rows_both(tmp_path, text):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())


def _touches(rows, column):
    """The fix's energy column is non-zero on some row: the wall or indenter acts."""
    return any(abs(float(r.split()[column])) > 1e-6 for r in rows[1:])


@pytest.mark.parametrize("name", list(WALLS))
def test_wall_region_rows_equal_lammps(tmp_path, name):
    start, wall, style, boundary, more, zbox = (WALLS[name] + ("p p p", "", "-4 4"))[:6]
    ref, ours = _rows_both(tmp_path, GAS.format(start=start, wall=wall, style=style, boundary=boundary, more=more,
                                                zbox=zbox))
    assert len(ref) == 22  # header + 21 rows
    assert ours == ref
    assert _touches(ref, 5)


@pytest.mark.parametrize("name", list(INDENTS))
def test_indent_rows_equal_lammps(tmp_path, name):
    (boundary, box), variables, indent = INDENTS[name]
    ref, ours = _rows_both(tmp_path, SLAB.format(boundary=boundary, box=box, vars=variables, indent=indent))
    assert len(ref) == 22
    assert ours == ref
    assert _touches(ref, 5)


BOX = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
region r sphere 2 2 2 2.0
region out sphere 2 2 2 1.0 side out
region can cylinder z 1.5 1.5 1.0 0 3
region wedge prism 1 2 1 2 1 2 0.2 0.1 0.1 side out
region cube block 1 2 1 2 1 2 side out
region floor plane 1 1 1 0 0 -1
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
{fix}
run 0
"""


@pytest.mark.parametrize("fix", [
    "fix 2 all wall/region r colloid 1 1 2.5",
    "fix 2 all wall/region r morse 1 1 2.5",
    "fix 2 all wall/region r morse 1 1 1 2.5 7",
    "fix 2 all wall/region out lj93 1 1 2.5",
    "fix 2 all wall/region can lj126 1 1 2.5",
    "fix 2 all wall/region wedge harmonic 1 1 2.5",
    "fix 2 all wall/region cube lj1043 1 1 2.5",
    "fix 2 all wall/region floor lj93 1 1 2.5",
    "region bad plane 1 1 1 0 0 0",
    "fix 2 all indent 10 cone q 1 1 1 2 0 1",
    "fix 2 all indent 10 cone z 1 1 1 2 0",
    "fix 2 all indent 10 cone z 1 1 -1 2 0 1",
    "fix 2 all indent 10 cone z 1 1 1 -2 0 1",
    "fix 2 all indent -10 sphere 1 1 1 1",
    "fix 2 all indent 10 sphere 1 1 1 -1",
    "fix 2 all indent 10 cylinder z 1 1 -1",
    "fix 2 all indent 10 cone z 1 1 1 1 0 1 sphere 1 1 1 1",
    "fix 2 all indent 10 cone z 1 1 1 1 0 1 side up",
])
def test_refusals_are_lammps_errors(tmp_path, fix):
    """The same one-line reason as LAMMPS's ERROR line (LAMMPS's text without its source tag)."""
    text = BOX.format(fix=fix)
    with pytest.raises(Exception) as err:
        lammps_run(text)
    lmp_msg = re.sub(r"\s*\(src/.*$", "", str(err.value).splitlines()[0]).replace("ERROR: ", "")
    lmp_msg = lmp_msg.split(": ", 1)[-1] if lmp_msg.startswith("ERROR on proc") else lmp_msg
    ours = script_error(write(tmp_path, text))
    assert ours.endswith(lmp_msg), (ours, lmp_msg)


@pytest.mark.parametrize("kind,name", [("wall", "cylinder-in"), ("indent", "cone-z-moving")])
def test_reference_backend_rows_equal_lammps(tmp_path, kind, name):
    """The reference backend (the test oracle; its wall and indenter loops are the host ones the
    cpu backend runs) prints LAMMPS's rows too (the first 10 steps: its pair forces are slow)."""
    if kind == "wall":
        start, wall, style, boundary, more, zbox = (WALLS[name] + ("p p p", "", "-4 4"))[:6]
        text = GAS.format(start=start, wall=wall, style=style, boundary=boundary, more=more, zbox=zbox)
    else:
        (boundary, box), variables, indent = INDENTS[name]
        text = SLAB.format(boundary=boundary, box=box, vars=variables, indent=indent)
    text = text.replace("run 100", "run 10")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, backend="reference", log=str(ours)).close()
    ref = _thermo_rows(open(lmp_log).read())
    assert len(ref) == 4 and _thermo_rows(ours.read_text()) == ref
