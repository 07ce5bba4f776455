"""compute temp/chunk and fix_modify virial against LAMMPS (the lammps module, same process):
printed thermo rows character for character and the fix ave/time file of the per-chunk values;
LAMMPS's refusals as one-line errors; PTX of the kernels added for them. The cuda backend under
the CUDA simulator against cpu, and the host copies of device-reduced computes, are in
cuda_sim_devcomp.py, run by test_cuda_simulator.py (every tests/cuda_sim_*.py, in a subprocess)."""
import os

import pytest

from conftest import lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

# 256-atom binary LJ liquid with a shear profile vy(x); four bin/1d chunks along x. tcom removes
# each chunk's vcm (a bias: fix temp/rescale given it, and velocity scale ... bias yes), tb
# removes temp/partial's bias, tdof sets adof/cdof.
TEMPCHUNK = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 8811
mass 1 1.0
mass 2 2.0
velocity all create 1.2 4411 loop geom
velocity all ramp vy -0.6 0.6 x 0 4 sum yes
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
fix 1 all nve
compute cc all chunk/atom bin/1d x lower 0.25 units reduced
compute tp all temp/partial 0 1 1
compute tall all temp/chunk cc temp kecom internal
compute tcom all temp/chunk cc temp kecom internal com yes
compute tdof all temp/chunk cc temp adof 2 cdof 1.5 com yes
compute tb all temp/chunk cc temp internal bias tp
fix 2 all ave/time 10 1 10 c_tcom[1] c_tcom[2] c_tcom[3] c_tall[1] c_tdof[1] c_tb[1] c_tb[2] mode vector file FILE
fix 3 all temp/rescale 5 1.0 1.0 0.02 0.5
fix_modify 3 temp tcom
thermo_style custom step temp c_tall c_tcom c_tdof c_tb c_tcom[1] c_tcom[4] c_tb[2]
thermo 10
run 40
velocity all scale 1.1 temp tcom bias yes
run 20
velocity all scale 0.9 temp tdof
run 20
"""


def _both(tmp_path, text, name):
    """(LAMMPS's rows, mdgpu's rows, LAMMPS's file, mdgpu's file) for ``text`` with FILE."""
    (tmp_path / "l").mkdir()
    (tmp_path / "m").mkdir()
    lf, mf = tmp_path / "l" / name, tmp_path / "m" / name
    lammps_run(text.replace("FILE", str(lf)), log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text.replace("FILE", str(mf)), log=str(tmp_path / "log.mdgpu")).close()
    rows = [_thermo_rows(open(tmp_path / f).read()) for f in ("log.lammps", "log.mdgpu")]
    files = [f.read_text() if f.exists() else None for f in (lf, mf)]
    return rows + files


def test_temp_chunk_rows_and_ave_time_file_equal_lammps(tmp_path):
    """Scalar, vector and per-chunk array of temp/chunk (com yes/no, bias, adof, cdof), used by
    a thermostat (LAMMPS's temp/chunk leaves its dof 0: temp/rescale does nothing) and by
    velocity scale with and without its bias (LAMMPS's vcm once per step: the thermo of the
    next run's set-up reuses the vcm from before the scaling)."""
    ref, ours, fref, fours = _both(tmp_path, TEMPCHUNK, "tc.out")
    assert len(ref) == 6 + 4 + 4  # header and rows of each run
    assert ours == ref
    assert fref.count("\n") > 3 + 5 * 8
    assert fours == fref


HEAD = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
compute cc all chunk/atom bin/1d x lower 0.25 units reduced
compute tp all temp/partial 0 1 1
compute tt all temp
"""


@pytest.mark.parametrize("line,message", [
    ("compute t all temp/chunk", "Illegal compute temp/chunk command: missing argument(s)"),
    ("compute t all temp/chunk nope", "Chunk/atom compute nope does not exist or is incorrect style for compute temp/chunk"),
    ("compute t all temp/chunk tt", "Chunk/atom compute tt does not exist or is incorrect style for compute temp/chunk"),
    ("compute t all temp/chunk cc com maybe", "Expected boolean parameter instead of 'maybe' in input script or data file"),
    ("compute t all temp/chunk cc bias zz", "Could not find compute zz for temperature bias"),
    ("compute t all temp/chunk cc bias tt", "Bias compute does not calculate a velocity bias"),
    ("compute t all temp/chunk cc com yes bias tp", "Cannot use both com and bias with compute temp/chunk"),
    ("compute t all temp/chunk cc temp foo", "Illegal compute temp/chunk command"),
    ("compute t all temp/chunk cc com", "Illegal compute temp/chunk command"),
    ("compute t all temp/chunk cc adof x", "Expected floating point parameter instead of 'x' in input script or data file"),
])
def test_temp_chunk_refusals_are_lammps_one_liners(tmp_path, line, message):
    with pytest.raises(Exception) as err:
        lammps_run(HEAD + line + "\n")
    assert message in str(err.value)  # LAMMPS itself refuses it with this message
    assert message in script_error(write(tmp_path, HEAD + line + "\n"))


# Walls on z (box units, inside a p p f box) and addforce on the lower half; fix_modify virial
# per fix, and two pressure computes: virial (pair + fixes) and NULL fix (fixes only).
VIRIAL = """
units lj
atom_style atomic
boundary p p f
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
region lower block INF INF INF INF INF 2
group lower region lower
fix 1 all nve
fix wl all wall/lj93 zlo -0.5 1.0 1.0 2.5 zhi EDGE 1.5 1.0 2.5 units box
fix wh all wall/harmonic zhi 7.0 2.0 1.0 1.5 units box
fix w6 all wall/lj126 zlo -1.0 0.5 1.0 2.5 units box
fix w4 all wall/lj1043 zhi 7.1 0.5 1.0 2.0 units box
fix af lower addforce 0.1 -0.2 0.3
fix_modify wl virial VW
fix_modify wh virial VH
fix_modify w6 virial VW
fix_modify w4 virial VH
fix_modify af virial VA
compute pv all pressure thermo_temp virial
compute pf all pressure NULL fix
compute pp all pressure thermo_temp ke pair
thermo_style custom step temp press pxx pyy pzz pxy pxz pyz c_pv c_pf c_pp
thermo 10
run 30
"""


@pytest.mark.parametrize("vw,vh,va", [("yes", "yes", "yes"), ("no", "no", "no"), ("yes", "no", "yes"),
                                      ("no", "yes", "no")])
def test_fix_modify_virial_pressure_rows_equal_lammps(tmp_path, vw, vh, va):
    text = VIRIAL.replace("VW", vw).replace("VH", vh).replace("VA", va)
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref, ours = (_thermo_rows(open(tmp_path / f).read()) for f in ("log.lammps", "log.mdgpu"))
    assert len(ref) == 5
    assert ours == ref


def test_fix_modify_virial_changes_the_pressure(tmp_path):
    """The wall and addforce virials are not negligible here: on and off print other rows."""
    rows = []
    for v in ("yes", "no"):
        text = VIRIAL.replace("VW", v).replace("VH", v).replace("VA", v)
        mdgpu_run(tmp_path, text, log=str(tmp_path / f"log.{v}")).close()
        rows.append(_thermo_rows(open(tmp_path / f"log.{v}").read()))
    assert rows[0][1].split()[:2] == rows[1][1].split()[:2]  # step, temp
    assert rows[0][1].split()[2] != rows[1][1].split()[2]  # press


@pytest.mark.parametrize("fix,message", [
    ("fix 9 all spring/self 1.0", "Fix 9 spring/self does not support fix_modify virial command"),
    ("fix 9 all setforce 0.0 NULL NULL", "Fix 9 setforce does not support fix_modify virial command"),
    ("fix 9 all aveforce 0.1 0.2 0.3", "Fix 9 aveforce does not support fix_modify virial command"),
    ("fix 9 all viscous 0.1", "Fix 9 viscous does not support fix_modify virial command"),
])
def test_fix_modify_virial_refusals_are_lammps_one_liners(tmp_path, fix, message):
    text = HEAD + fix + "\nfix_modify 9 virial yes\n"
    with pytest.raises(Exception) as err:
        lammps_run(text)
    assert message in str(err.value)
    assert message in script_error(write(tmp_path, text))


def test_stress_atom_includes_the_fix_virials_as_lammps(tmp_path):
    """compute stress/atom (default terms: pair, fix, ke) with fix_modify virial yes: the sums
    of its columns equal LAMMPS's (the walls' and addforce's per-atom virials included)."""
    text = (VIRIAL.replace("VW", "yes").replace("VH", "yes").replace("VA", "yes")
            .replace("thermo_style custom step temp press pxx pyy pzz pxy pxz pyz c_pv c_pf c_pp",
                     "compute s all stress/atom NULL\ncompute sr all reduce sum c_s[1] c_s[2] c_s[3] c_s[4] c_s[6]\n"
                     "compute sp all stress/atom NULL pair\ncompute spr all reduce sum c_sp[3]\n"
                     "thermo_style custom step temp c_sr[1] c_sr[2] c_sr[3] c_sr[4] c_sr[5] c_spr")
            .replace("run 30", "run 20"))
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref, ours = (_thermo_rows(open(tmp_path / f).read()) for f in ("log.lammps", "log.mdgpu"))
    assert len(ref) == 4
    assert ours == ref


def test_fix_modify_virial_with_a_barostat_is_refused(tmp_path):
    text = VIRIAL.replace("VW", "yes").replace("VH", "no").replace("VA", "no").replace(
        "fix 1 all nve", "fix 1 all nph x 1.0 1.0 1.0").replace("boundary p p f", "boundary p p f")
    with pytest.raises(Exception) as err:
        mdgpu_run(tmp_path, text)
    assert "fix_modify virial yes of fix wall/lj93 with fix nph is not supported by mdgpu" in str(err.value)


@pytest.mark.skipif(os.environ.get("NUMBA_ENABLE_CUDASIM") == "1", reason="compile_ptx needs the real target")
@pytest.mark.parametrize("mode", ["double", "mixed", "single"])
def test_devcomp_kernels_compile_to_ptx(mode):
    """The kernels this part adds (compiled on first use, so not in kernels.KERNELS) compile for
    sm_80 in every precision with the argument types the backend launches them with; msd's
    scalar program compiles as the one-thread kernel."""
    from numba import cuda, float64, from_dtype, int32, int64, types

    import numpy as np
    from mdgpu.backends.cuda import groups
    from mdgpu.backends.cuda.precision import PRECISION
    from mdgpu.compute.msd import xcm_program
    prec = PRECISION[mode]
    S = from_dtype(np.dtype(prec.store))

    def arr(t, nd=1):
        return types.Array(t, nd, "C")
    S1, S2, I1, I2, L1, F1, F2 = arr(S), arr(S, 2), arr(int32), arr(int32, 2), arr(int64), arr(float64), arr(float64, 2)
    cases = [
        (groups.unwrapped_rows, (S2, I2, S1, int64, I1, int64, int64, float64, float64, float64, F2)),
        (groups.make_wall_virial(prec), (S2, I1, int64, int64, int64, int64, float64, float64, F1, float64, F2)),
        (groups.vacf_rows, (S2, L1, I1, int64, int64, F1, F2)),
        (groups.msd_rows, (S2, I2, S1, int64, L1, I1, int64, int64, float64, float64, float64, F1, F1, int64, F2)),
        (groups.program_kernel(xcm_program), (F1, float64, float64)),
    ]
    for fn, sig in cases:
        ptx = cuda.compile_ptx(fn, sig, cc=(8, 0))[0]
        assert ".entry" in ptx, fn.__name__
