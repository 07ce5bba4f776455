"""fix ave/time, fix print, fix vector and equal-style variables of computes, fixes and groups
against LAMMPS (the lammps module, same process): printed thermo rows, fix print lines and
every fix ave/time file equal LAMMPS's; LAMMPS's refusals as the same one-line errors; the
cuda backend under the CUDA simulator against cpu (cuda_sim_averages.py, run by test_cuda_simulator.py)."""
import os
import re
import subprocess
import sys

import pytest

import mdgpu
from conftest import INPUTS, lammps_run, script_error, write

HERE = os.path.dirname(os.path.abspath(__file__))
AVERAGE_FILES = ("ave_scalar.txt", "ave_running.txt", "ave_window.txt", "ave_vector.txt", "print.txt")


def _printed(text):
    """Thermo header and rows, and fix print lines ("step ..."), in printed order."""
    keep = []
    on = False
    for line in text.splitlines():
        if line.lstrip().startswith("Step"):
            on = True
        elif line.startswith("Loop time"):
            on = False
        if on or line.startswith("step "):
            keep.append(line)
    return keep


def _run_both(tmp_path, monkeypatch, text, name="in.test"):
    """Run ``text`` in LAMMPS (in tmp/lammps) and mdgpu (in tmp/mdgpu); their printed lines."""
    out = {}
    for who in ("lammps", "mdgpu"):
        d = tmp_path / who
        d.mkdir()
        monkeypatch.chdir(d)
        log = str(d / "log.txt")
        if who == "lammps":
            lammps_run(text, log=log).close()
        else:
            mdgpu.Simulation.from_lammps(write(d, text, name), backend="cpu", log=log).close()
        out[who] = _printed(open(log).read())
    return out["lammps"], out["mdgpu"]


def test_averages_input_rows_and_files_equal_lammps(tmp_path, monkeypatch):
    text = open(os.path.join(INPUTS, "in.averages")).read()
    ref, ours = _run_both(tmp_path, monkeypatch, text)
    assert len([r for r in ref if not r.startswith("step")]) == 7  # header + steps 0, 20, ..., 100
    assert sum(r.startswith("step ") for r in ref) == 5            # fix print at 0, 25, 50, 75, 100
    assert ours == ref
    for name in AVERAGE_FILES:
        lmp = (tmp_path / "lammps" / name).read_text()
        assert lmp.count("\n") > 3, name
        assert (tmp_path / "mdgpu" / name).read_text() == lmp, name


def test_diffusion_input_with_computes_equals_lammps(tmp_path, monkeypatch):
    """c_ values (thermo_temp, a group temp, pe, thermo_press entries, msd, ke/atom) in fix
    ave/time, ave/histo, vector and variables; f_ keywords in thermo."""
    text = open(os.path.join(INPUTS, "in.diffusion")).read()
    ref, ours = _run_both(tmp_path, monkeypatch, text)
    assert len(ref) == 7
    assert ours == ref
    for name in ("cave.txt", "cvec.txt", "cke.txt", "chisto.txt"):
        lmp = (tmp_path / "lammps" / name).read_text().splitlines()
        our = (tmp_path / "mdgpu" / name).read_text().splitlines()
        assert len(lmp) > 4 and len(our) == len(lmp), name
        for a, b in zip(lmp, our):
            wa, wb = a.split(), b.split()
            if name == "chisto.txt" and len(wa) == 6 and not a.startswith("#"):  # 17-digit min/max
                assert wa[:4] == wb[:4] and all(abs(float(x) - float(y)) <= 1e-12 * max(1, abs(float(x)))
                                                for x, y in zip(wa[4:], wb[4:])), (a, b)
            else:
                assert a == b, (name, a, b)


def test_group_functions_equal_lammps(tmp_path, monkeypatch):
    text = open(os.path.join(INPUTS, "in.group_functions")).read()
    ref, ours = _run_both(tmp_path, monkeypatch, text)
    assert len(ref) == 5
    assert ours[0] == ref[0]
    header = ref[0].split()
    for r, o in zip(ref[1:], ours[1:]):
        rv, ov = r.split(), o.split()
        for col, a, b in zip(header, rv, ov):
            if col in ("v_fx", "v_fy") and r.split()[0] == "0":
                # the lattice's force sums are zero up to rounding (1e-13) at step 0
                assert abs(float(a) - float(b)) < 1e-11
            else:
                assert a == b, (col, r, o)


def test_fix_print_and_vector_across_two_runs_equal_lammps(tmp_path, monkeypatch):
    """fix print every N, to a file appended to with a title, timed by a stagger() variable;
    fix vector grows across runs and slope()/ave()/trap() read it; print after the run."""
    text = HEAD + """
variable t equal temp
variable e equal pe
fix pr all print 5 "step $(step) t $(v_t:%.10f) e $(v_e:%.4f)" file pr.txt
fix pr2 all print 7 "step-only-file $(v_e:%.9f)" append pr2.txt screen no title "# mine"
variable nx equal stagger(10,3)
fix pr3 all print v_nx "step staggered $(step)"
fix v1 all vector 5 v_t
fix v2 all vector 10 v_t v_e
variable s1 equal slope(f_v1)
variable s2 equal slope(f_v2[2])
variable a1 equal f_v1[1]+ave(f_v1)+f_v2[1][2]+trap(f_v2[1])
thermo_style custom step temp pe v_s1 v_s2 v_a1
thermo 10
run 20
run 10
print "step after $(f_v1[2]:%.12f) $(sum(f_v1):%.12f) $(count(all))"
"""
    for who in ("lammps", "mdgpu"):
        (tmp_path / who).mkdir()
        (tmp_path / who / "pr2.txt").write_text("# before\n")
    lmp_dir, our_dir = tmp_path / "lammps", tmp_path / "mdgpu"
    monkeypatch.chdir(lmp_dir)
    lammps_run(text, log=str(lmp_dir / "log.txt")).close()
    monkeypatch.chdir(our_dir)
    mdgpu.Simulation.from_lammps(write(our_dir, text), backend="cpu", log=str(our_dir / "log.txt")).close()
    ref, ours = (_printed((d / "log.txt").read_text()) for d in (lmp_dir, our_dir))
    assert sum("staggered" in r for r in ref) == 6 and sum(r.startswith("step after") for r in ref) == 1
    assert ours == ref
    for name in ("pr.txt", "pr2.txt"):
        assert (our_dir / name).read_text() == (lmp_dir / name).read_text()
    assert (our_dir / "pr2.txt").read_text().startswith("# before\n# mine\n")


def test_math_and_vector_variables_equal_lammps(tmp_path, monkeypatch):
    text = HEAD + """
variable r equal ramp(1,3)
variable s equal stagger(10,3)
variable l equal logfreq(2,3,10)
variable l2 equal logfreq2(2,4,10)
variable st equal stride(3,25,4)
variable vd equal vdisplace(1,0.5)
variable cw equal cwiggle(1,0.5,0.01)
variable vv vector [1,3,7,10]
variable vs vector v_vv*2+1
variable e1 equal v_vv[3]+sum(v_vs)+max(v_vs)+ave(v_vv)+trap(v_vv)+slope(v_vs)+min(v_vv)
variable i internal 2.5
variable f format e1 %.3f
variable ff equal v_f*2+v_i+(1|^0)+(yes&&off)
thermo_style custom step v_r v_s v_l v_l2 v_st v_vd v_cw v_e1 v_ff
thermo 1
run 30
print "step vv ${vv} vs ${vs} f ${f}"
variable ra equal random(0,10,12345)
variable rn equal normal(1,2,999)
print "step random $(v_ra:%.12f) $(v_rn:%.12f) $(v_rn:%.12f) $(v_ra:%.12f) $(v_rn:%.12f)"
"""
    ref, ours = _run_both(tmp_path, monkeypatch, text)
    assert len(ref) == 34 and ref[-1].startswith("step random")
    assert ours == ref


def test_ave_atom_dump_equals_lammps(tmp_path, monkeypatch):
    """fix ave/atom of x vy fz in a sub-group, and an ave/atom of its column, dumped by
    dump custom f_ columns every Nfreq steps: the same file as LAMMPS's."""
    text = HEAD + """
fix av lower ave/atom 2 3 10 x vy fz
fix av1 all ave/atom 10 2 20 f_av[2]
dump 1 all custom 20 dump.txt id f_av[1] f_av[2] f_av[3] f_av1
dump_modify 1 sort id format float %.10g
thermo 10
run 40
"""
    _run_both(tmp_path, monkeypatch, text)
    ref = (tmp_path / "lammps" / "dump.txt").read_text()
    assert ref.count("ITEM: TIMESTEP") == 3 and " 0 0 0 0\n" in ref  # atoms outside the group
    assert (tmp_path / "mdgpu" / "dump.txt").read_text() == ref


HISTO = """
variable e equal pe
fix h1 all ave/histo 2 5 10 0.5 2.0 6 v_t v_t file h1.txt
fix h2 all ave/histo 5 2 10 -3 3 10 vx vy mode vector file h2.txt ave running
fix h3 all ave/histo 10 1 10 -2 2 4 vz mode vector file h3.txt beyond extra
variable a1 equal f_h1[1]+f_h1[2]
variable a2 equal f_h2[3][3]
thermo_style custom step temp pe v_a1 v_a2
thermo 10
run 30
fix h4 lower ave/histo 5 2 10 -2 0.5 5 vz ave window 2 beyond end mode vector file h4.txt
fix h5 all ave/histo 5 1 5 -1 1 4 vx mode vector file h5.txt title1 "# velocities" overwrite ave running
run 20
"""


def test_ave_histo_files_equal_lammps(tmp_path, monkeypatch):
    """Histograms of global scalars, per-atom velocities (running, beyond extra/end, window,
    overwrite, title): LAMMPS's files; min/max are printed with all 17 digits, which carry the
    1e-15 rounding of the dynamics, so those two fields are compared to 1e-12."""
    text = HEAD + HISTO
    ref, ours = _run_both(tmp_path, monkeypatch, text)
    assert len(ref) == 5 + 4  # two runs: header and rows 0-30, header and rows 30-50
    assert ours == ref
    for name in ("h1.txt", "h2.txt", "h3.txt", "h4.txt", "h5.txt"):
        lmp = (tmp_path / "lammps" / name).read_text().splitlines()
        our = (tmp_path / "mdgpu" / name).read_text().splitlines()
        assert len(lmp) > 4 and len(our) == len(lmp), name
        for a, b in zip(lmp, our):
            wa, wb = a.split(), b.split()
            if len(wa) == 6 and not a.startswith("#"):
                assert wa[:4] == wb[:4], (name, a, b)
                assert all(abs(float(x) - float(y)) <= 1e-12 * max(1.0, abs(float(x)))
                           for x, y in zip(wa[4:], wb[4:])), (name, a, b)
            else:
                assert a == b, (name, a, b)


CORRELATE = """
variable px equal pxy
variable py equal pxz
variable pz equal pyz
fix c1 all ave/correlate 2 4 10 v_t v_px file c1.txt
fix c2 all ave/correlate 1 5 10 v_px v_py v_pz type upper ave running file c2.txt overwrite
fix c3 all ave/correlate 5 2 10 v_px v_py v_pz type lower file c3.txt prefactor 2.5
fix c4 all ave/correlate 5 2 10 v_px v_py v_pz type auto/upper file c4.txt start 10
fix c5 all ave/correlate 5 2 10 v_px v_py v_pz type auto/lower file c5.txt title2 "# two"
fix c6 all ave/correlate 2 5 10 v_px v_py type full file c6.txt ave running
variable a equal f_c1[2][3]+f_c2[3][4]+f_c6[4][5]
thermo_style custom step temp pxy pxz v_a
thermo 10
run 40
"""


def test_ave_correlate_files_equal_lammps(tmp_path, monkeypatch):
    """Each correlation type, ave one/running, overwrite, prefactor, start, titles; the global
    array through a variable in thermo."""
    ref, ours = _run_both(tmp_path, monkeypatch, HEAD + CORRELATE)
    assert len(ref) == 6
    assert ours == ref
    for k in range(1, 7):
        name = f"c{k}.txt"
        lmp = (tmp_path / "lammps" / name).read_text()
        assert lmp.count("\n") > 5, name
        assert (tmp_path / "mdgpu" / name).read_text() == lmp, name


HEAD = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
fix 1 all nve
region half block 0 1.5 INF INF INF INF
group lower region half
variable t equal temp
variable str string abc
variable one equal step/2
"""

REFUSALS = [
    # fix ave/time
    "fix 2 all ave/time 2 3 4 v_t",               # Nrepeat * Nevery > Nfreq
    "fix 2 all ave/time 3 2 4 v_t",               # Nfreq not a multiple of Nevery
    "fix 2 all ave/time 0 2 4 v_t",
    "fix 2 all ave/time 2 0 4 v_t",
    "fix 2 all ave/time 2 2 0 v_t",
    "fix 2 all ave/time 2 2 4",
    "fix 2 all ave/time 2 2 4 zz",
    "fix 2 all ave/time 2 2 4 c_foo",
    "fix 2 all ave/time 2 2 4 f_foo",
    "fix 2 all ave/time 2 2 4 v_foo",
    "fix 2 all ave/time 2 2 4 f_1",
    "fix 2 all ave/time 2 2 4 v_str",
    "fix 2 all ave/time 2 2 4 v_t bogus 3",
    "fix 2 all ave/time 2 2 4 v_t ave foo",
    "fix 2 all ave/time 2 2 4 v_t ave window 0",
    "fix 2 all ave/time 2 2 4 v_t off 3",
    "fix 2 all ave/time 2 2 4 v_t mode foo",
    "fix 2 all ave/time 2 2 4 v_t file",
    "fix 2 all ave/time 2 2 4 v_t mode vector",
    "fix 3 all ave/time 4 1 4 v_t\nfix 2 all ave/time 2 2 4 f_3",
    "fix 3 all ave/time 4 1 4 v_t v_t\nfix 2 all ave/time 4 1 4 f_3[3]",
    # fix print, fix vector
    "fix 2 all print 0 hello",
    "fix 2 all print 5 hello screen maybe",
    "fix 2 all print 5",
    "fix 2 all print 5 hi bogus",
    "fix 2 all vector 0 v_t",
    "fix 2 all vector 5",
    "fix 2 all vector 5 c_foo",
    "fix 2 all vector 5 v_t zz",
    # fix ave/atom
    "fix 2 all ave/atom 0 2 4 x",
    "fix 2 all ave/atom 2 3 4 x",
    "fix 2 all ave/atom 2 0 4 x",
    "fix 2 all ave/atom 2 2 0 x",
    "fix 2 all ave/atom 2 2 4",
    "fix 2 all ave/atom 2 2 4 bogus",
    "fix 2 all ave/atom 2 2 4 xu",
    "fix 2 all ave/atom 2 2 4 c_foo",
    "fix 2 all ave/atom 2 2 4 v_t",
    "fix 2 all ave/atom 2 2 4 f_1",
    "fix 2 all ave/atom 2 2 4 x\nfix 3 all ave/atom 2 2 4 f_2",
    # fix ave/histo
    "fix 2 all ave/histo 0 2 4 0 1 5 v_t",
    "fix 2 all ave/histo 2 3 4 0 1 5 vx",
    "fix 2 all ave/histo 2 0 4 0 1 5 vx mode vector",
    "fix 2 all ave/histo 2 2 4 1 0 5 vx",
    "fix 2 all ave/histo 2 2 4 0 1 5 vx mode vector beyond foo",
    "fix 2 all ave/histo 2 2 4 0 1 5 bogus",
    "fix 2 all ave/histo 2 2 4 0 1 5",
    "fix 2 all ave/histo 2 2 4 0 1 5 c_foo",
    "fix 2 all ave/histo 2 2 4 0 1 5 vx bogus 2",
    "fix 2 all ave/histo 2 2 4 0 1 5 v_t mode vector",
    # fix ave/correlate
    "fix 2 all ave/correlate 0 2 4 v_t",
    "fix 2 all ave/correlate 2 0 4 v_t",
    "fix 2 all ave/correlate 2 2 0 v_t",
    "fix 2 all ave/correlate 3 2 4 v_t",
    "fix 2 all ave/correlate 2 5 4 v_t",
    "fix 2 all ave/correlate 2 2 4 v_t type foo",
    "fix 2 all ave/correlate 2 2 4 v_t ave window 2",
    "fix 2 all ave/correlate 2 2 4 v_t bogus",
    "fix 2 all ave/correlate 2 2 4",
    "fix 2 all ave/correlate 2 2 4 c_foo",
    "fix 2 all ave/correlate 2 2 4 v_t overwrite",
    "fix 2 all ave/correlate 2 2 4 zz",
    # computes as inputs
    "compute k all ke/atom\nfix 2 all ave/time 2 2 4 c_k",
    "fix 2 all ave/time 2 2 4 c_thermo_temp[9]",
    "fix 2 all ave/time 2 2 4 c_thermo_press[2] mode vector",
    "compute k all ke/atom\nfix 2 all ave/atom 2 2 4 c_k[2]",
    "fix 2 all ave/atom 2 2 4 c_thermo_temp",
    "compute k all ke/atom\nvariable a equal c_k",          # per-atom compute, no index
    "variable a equal c_thermo_temp[7]",
    "variable a equal c_thermo_temp[0]",
    "compute k all ke/atom\nvariable a equal c_k[5]",
    # references in equal-style variables, refused when the run evaluates them
    "variable a equal c_zz",
    "variable a equal f_zz",
    "variable a equal f_1",
    "fix 3 all ave/time 4 1 4 v_one\nvariable a equal f_3[1]",
    "fix 3 all ave/time 4 1 4 v_one v_one\nvariable a equal f_3[5]",
    "variable a equal count(nogroup)",
    "variable a equal xcm(lower)",
    "variable a equal xcm(lower,w)",
    "variable a equal bound(lower,w)",
    "variable a equal sum(v_zz)",
    "variable a equal sum(f_1)",
    "variable a equal sum(f_zz)",
    "variable w vector [1,2]\nvariable a equal v_w",
    "variable w vector [1,2]\nvariable a equal v_w[3]",
    "variable a equal v_str",
    "fix 3 all ave/time 2 2 4 v_one\nvariable a equal f_3\nthermo 1",   # read at step 1: not its time
]


def _lammps_error(text):
    """LAMMPS's error message for ``text`` without its prefix, source location and echo."""
    with pytest.raises(Exception) as err:
        lammps_run(text).close()
    first = str(err.value).splitlines()[0]
    first = re.sub(r"^ERROR( on proc \d+)?: ", "", first)
    return re.sub(r" \(src/[^)]*\)$", "", first)


@pytest.mark.parametrize("extra", REFUSALS)
def test_refusals_equal_lammps(tmp_path, extra):
    uses_a = "variable a " in extra
    text = HEAD + extra + "\n" + ("thermo_style custom step v_a\nrun 3\n" if uses_a else "run 0\n")
    expected = _lammps_error(text)
    path = write(tmp_path, text)
    ours = script_error(path)
    assert ours.startswith(path + ":")
    assert ours.split(": ", 2)[2] == expected


