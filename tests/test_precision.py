"""Precision modes of the cpu backend: measured error bounds, float32 code generation."""
import re

import numba
import numpy as np
import pytest

import mdgpu
from mdgpu.backends import make_backend
from mdgpu.backends.cpu import pair_kernels
from mdgpu.styles import load

from conftest import write

MELT = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 5 0 5 0 5
create_box {ntypes} box
create_atoms 1 box
{extra}
mass * 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
{coeff}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
thermo 10
thermo_style custom step temp pe ke etotal press
run {steps}
"""


def _melted(tmp_path, ntypes=1, steps=100):
    extra = ""
    coeff = "pair_coeff 1 2 0.8 1.1 2.5\npair_coeff 2 2 0.5 0.9 2.5" if ntypes == 2 else ""
    text = MELT.format(ntypes=ntypes, extra=extra, coeff=coeff, steps=steps)
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", precision="double")
    if ntypes == 2:
        sim.state.types[::3] = 2  # a mixture on the melted configuration
    return sim


def _forces(sim, precision):
    st = sim.state
    be = make_backend("cpu", precision)
    counts = np.bincount(st.types, minlength=st.ntypes + 1)
    tables = sim.pair.tables(counts)
    be.attach(st, tables, 0.3)
    be.build_neighbors(st)
    r = be.compute_forces(st, True, True)
    return st.f.copy(), r


@pytest.mark.parametrize("ntypes", [1, 2])
def test_force_energy_virial_error_against_double(tmp_path, ntypes):
    sim = _melted(tmp_path, ntypes)
    fd, rd = _forces(sim, "double")
    scale = np.sqrt((fd * fd).sum(axis=1).mean())
    # Bounds from measurement (rms relative force error: mixed ~6e-7, single ~8e-6), x10 margin.
    for prec, f_tol in (("mixed", 1e-5), ("single", 1e-4)):
        f, r = _forces(sim, prec)
        assert r.finite
        df = np.sqrt(((f - fd) ** 2).sum(axis=1))
        assert np.sqrt((df * df).mean()) / scale < f_tol, prec
        assert abs(r.energy - rd.energy) / abs(rd.energy) < 1e-5, prec
        assert np.allclose(r.virial, rd.virial, rtol=1e-4, atol=1e-2 * np.abs(rd.virial).max()), prec


def test_precisions_track_double_nve(tmp_path):
    """200 NVE steps: TotEng conserved in every mode (LAMMPS's in.lj thermo as reference)."""
    rows = {}
    for prec in ("double", "mixed", "single"):
        sim = mdgpu.Simulation.from_lammps(write(tmp_path, MELT.format(ntypes=1, extra="", coeff="", steps=200)),
                                           backend="cpu", precision=prec)
        rows[prec] = sim.thermo
    e_d = rows["double"]["TotEng"]
    for prec in ("mixed", "single"):
        e = rows[prec]["TotEng"]
        assert np.isfinite(e).all()
        assert np.abs(e - e_d).max() < 2e-3, prec  # measured: mixed 1e-6, single 1e-4
        # Conservation as good as double's (which changes by ~1e-2 while the lattice melts).
        assert abs((e[-1] - e[0]) - (e_d[-1] - e_d[0])) < 1e-3, prec


def _ops(kernel, args):
    d = numba.njit(parallel=False, fastmath=pair_kernels.FASTMATH, error_model="numpy")(kernel.py_func)
    d(*args)
    ir = "\n".join(d.inspect_llvm().values())
    return re.findall(r"= (fmul|fdiv|fadd|fsub)(?: [a-z]+)* (double|<\d+ x double>|float|<\d+ x float>)", ir)


@pytest.mark.parametrize("style", sorted(load("pair")))
@pytest.mark.parametrize("prec", ["mixed", "single"])
def test_float32_kernels_have_no_double_arithmetic(prec, style):
    """numba promotes float32 expressions with a float64 literal or scalar to double: the
    pair math of the float32 kernels must contain no double multiply or divide (double adds
    only where energy/virial/forces are meant to accumulate in float64)."""
    f32 = np.float32
    n, stride = 16, 8
    rng = np.random.default_rng(0)
    x = rng.random((2 * n, 3)) * 3
    if prec == "single":
        x = x.astype(f32)
    nbr = ((np.arange(n * stride) % (2 * n - 1)) + 1).astype(np.int32)  # never atom i itself at k=0
    nbro = (nbr % n).astype(np.int32)
    cnt = np.full(n, stride, np.int32)
    bounds = np.array([0, n // 2, n], np.int64)
    adt = np.float64 if prec == "mixed" else f32
    cls = load("pair")[style]
    pair = cls(1, 2.5)
    pair.set(1, 1, *[1.0] * len(cls.coeff_names))
    t = pair.tables()
    p = tuple(f32(v) for v in t.params(t.coeff, 1, 1))
    args = (x, nbro, n, nbr, cnt, stride, bounds, p, f32(6.25), np.zeros((2, n, 3), adt),
            np.zeros((2, 3, stride), f32), np.zeros((2, 8)))
    forces_only, with_ev = (pair_kernels.kernels(t.evaluate, t.params, prec, ev)[0] for ev in (False, True))
    for kernel in (forces_only, with_ev):
        ops = _ops(kernel, args)
        assert ops, "no float arithmetic found: the IR pattern is stale"
        bad = [o for o in ops if o[0] in ("fmul", "fdiv") and "double" in o[1]]
        assert not bad, (kernel.__name__, bad)
        if prec == "single" and kernel is forces_only and style == "lj/cut":
            # The force-only single kernel: float32 throughout, vectorised.
            assert any("x float" in o[1] for o in ops)
            assert not [o for o in ops if "x double" in o[1]]


def test_double_path_unchanged_and_modes_in_log(tmp_path):
    text = MELT.format(ntypes=1, extra="", coeff="", steps=0)
    out = {}
    for prec in ("double", "mixed", "single"):
        log = tmp_path / f"log.{prec}"
        sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", precision=prec, log=str(log))
        sim.close()
        assert f"{prec} precision" in log.read_text()
        out[prec] = sim.thermo["PotEng"][0]
    ref = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="reference").thermo["PotEng"][0]
    assert out["double"] == pytest.approx(ref, rel=1e-13)
    assert out["single"] == pytest.approx(ref, rel=1e-5)
