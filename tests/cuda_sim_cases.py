"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py in a subprocess with
NUMBA_ENABLE_CUDASIM=1; or directly: NUMBA_ENABLE_CUDASIM=1 python -m pytest tests/cuda_sim_cases.py).
Systems stay <= 500 atoms: the simulator runs each thread as Python."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

sys.path.insert(0, os.path.dirname(__file__))
from cuda_helpers import (A_LJ, CASES, Transfers, build_case, copy_state, cpu_forces, evaluate,  # noqa: E402
                          fcc, float32_bounds, lj_params, make_state, random_gas)
from numba import cuda  # noqa: E402

from mdgpu.backends import make_backend  # noqa: E402
from mdgpu.backends.cuda import CUDABackend  # noqa: E402
from mdgpu.backends.cuda import control as C  # noqa: E402
from mdgpu.backends.cuda.cell_list import VARIANTS, CellList  # noqa: E402
from mdgpu.backends.cuda.kernels import Kernels  # noqa: E402
from mdgpu.backends.cuda.precision import BLOCK, PRECISION  # noqa: E402
from mdgpu.backends.cuda.scan import ScanPlan  # noqa: E402
from mdgpu.styles import lookup  # noqa: E402

K = Kernels(PRECISION["double"])


def launch(kernel, nb, *args):
    kernel[nb, BLOCK](*args)


def ctl_always():
    return cuda.to_device(C.new_control())


# --- forces, energy, virial against the cpu backend ---------------------------------------
@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("path", ["list", "cells"])
def test_double_equals_cpu(case, path):
    st, params = build_case(case)
    f0, e0, w0 = cpu_forces(st, params)
    f1, e1, w1 = evaluate(CUDABackend("double", force_path=path), st, params)
    scale = np.abs(f0).max()
    assert scale > 0.1
    assert np.abs(f1 - f0).max() <= 1e-12 * scale
    assert e1 == pytest.approx(e0, rel=1e-12)
    np.testing.assert_allclose(w1, w0, rtol=0, atol=1e-12 * np.abs(w0).max())


@pytest.mark.parametrize("case", ["fcc_two_cells_per_side", "gas_three_types_cuts", "tiny_box_below_rc"])
@pytest.mark.parametrize("mode", ["mixed", "single"])
def test_float32_modes_within_error_budget(case, mode):
    """Per atom and component |f - f_cpu| within the rounding budget of the mode
    (cuda_helpers.float32_bounds); and the error is really float32-sized, not zero."""
    st, params = build_case(case)
    f0, e0, w0 = cpu_forces(st, params)
    f1, e1, w1 = evaluate(CUDABackend(mode), st, params)
    fb, eb, wb = float32_bounds(mode, st, params)
    order = np.argsort(st.ids)
    assert (np.abs(f1 - f0) <= fb[order][:, None]).all(), (np.abs(f1 - f0).max(axis=1) / fb[order]).max()
    assert abs(e1 - e0) <= eb
    assert (np.abs(w1 - w0)[:3] <= wb).all()
    assert np.abs(f1 - f0).max() > 1e-10 * np.abs(f0).max()  # float32 arithmetic did happen


def test_energy_virial_only_when_requested():
    st, params = build_case("gas_two_types_shift")
    be = CUDABackend("double")
    st = copy_state(st)
    be.attach(st, params.tables(), 0.3)
    be.build_neighbors(st)
    n0 = be.launches
    r = be.compute_forces(st, False, False)
    assert r.energy is None and r.virial is None and be.launches == n0 + 1  # one kernel, no reduction
    r = be.compute_forces(st, True, False)
    assert r.energy is not None and r.virial is None


# --- the other pair styles through the same generic kernels ---------------------------------
# Two types, one like pair with its own cutoff, the cross pair mixed (by the rule given).
STYLE_CASES = {
    "lj/smooth/linear": dict(rc=2.5, mix="arithmetic", rmin=0.85,
                             pairs=[(1, 1, (1.0, 1.0), None), (2, 2, (0.7, 1.1), 2.2)]),
    "soft": dict(rc=1.2, mix="geometric", rmin=0.3, pairs=[(1, 1, (8.0,), None), (2, 2, (3.0,), 1.05)]),
}


def style_case(style):
    """A 100-atom, two-type gas (box 6 x 6.5 x 5.5, several cells per side) and the style's
    coefficients."""
    spec = STYLE_CASES[style]
    rng = np.random.default_rng(sum(map(ord, style)))
    L = np.array([6.0, 6.5, 5.5])
    x = random_gas(rng, 100, L, rmin=spec["rmin"])
    types = rng.integers(1, 3, len(x))
    pair = lookup("pair", style)(2, spec["rc"])
    pair.mix = spec["mix"]
    for i, j, coeffs, cut in spec["pairs"]:
        pair.set(i, j, *coeffs, cut)
    return make_state(L, x, types, 2), pair


@pytest.mark.parametrize("style", sorted(STYLE_CASES))
@pytest.mark.parametrize("path", ["list", "cells"])
def test_style_double_equals_cpu(style, path):
    st, pair = style_case(style)
    f0, e0, w0 = cpu_forces(st, pair)
    f1, e1, w1 = evaluate(CUDABackend("double", force_path=path), st, pair)
    scale = np.abs(f0).max()
    assert scale > 0.1 and abs(e0) > 0.1  # the pairs inside the cutoffs do interact
    assert np.abs(f1 - f0).max() <= 1e-12 * scale
    assert e1 == pytest.approx(e0, rel=1e-12)
    np.testing.assert_allclose(w1, w0, rtol=0, atol=1e-12 * np.abs(w0).max())


STYLE_SCRIPTS = {
    "lj/smooth/linear": "pair_style lj/smooth/linear 2.5\npair_coeff 1 1 1.0 1.0\npair_coeff 2 2 0.7 1.1 2.2\n"
                        "pair_modify mix arithmetic\n",
    "soft": "pair_style soft 1.2\npair_coeff 1 1 8.0\npair_coeff 2 2 3.0 1.05\n",
}


@pytest.mark.parametrize("style", sorted(STYLE_SCRIPTS))
def test_style_thermo_equals_cpu(tmp_path, style):
    """A 10-step run of 108 atoms, two types (the cross pair mixed): the cuda backend's thermo
    rows equal the cpu backend's."""
    import mdgpu
    script = tmp_path / "in.style"
    script.write_text("units lj\natom_style atomic\nlattice fcc 0.8442\nregion box block 0 3 0 3 0 3\n"
                      "region left block 0 1.4 0 3 0 3\nregion right block 1.4 3 0 3 0 3\n"
                      "create_box 2 box\ncreate_atoms 1 region left\ncreate_atoms 2 region right\n"
                      "mass 1 1.0\nmass 2 1.5\nvelocity all create 1.44 87287 loop geom\n"
                      + STYLE_SCRIPTS[style] +
                      "neighbor 0.3 bin\nneigh_modify delay 0 every 2 check yes\nfix 1 all nve\nthermo 2\nrun 10\n")
    runs = [mdgpu.Simulation.from_lammps(str(script), backend=b) for b in ("cpu", "cuda")]
    assert runs[0].state.natoms == 108 and set(runs[0].state.types) == {1, 2}
    assert len(runs[0].thermo["Step"]) == 6
    for key in ("Temp", "E_pair", "TotEng", "Press"):
        np.testing.assert_allclose(runs[1].thermo[key], runs[0].thermo[key], rtol=1e-10)
    assert np.ptp(runs[0].thermo["E_pair"]) > 0  # the atoms did move under the style's forces


# --- dynamics -------------------------------------------------------------------------------
def lj_melt(ncell=4, seed=3):
    rng = np.random.default_rng(seed)
    L = ncell * A_LJ
    x = np.mod(fcc((ncell,) * 3, A_LJ, 0.0, rng), L)
    st = make_state([L] * 3, x, np.ones(len(x), dtype=int), 1, masses=[1.0])
    st.v = rng.normal(0, np.sqrt(1.44), x.shape)
    st.v -= st.v.mean(axis=0)
    return st


def run_nve(backend, st, params, steps, every, check, device_decision):
    """Velocity Verlet with LAMMPS's neighbour rule; returns (unwrapped positions by id, energies)."""
    st = copy_state(st)
    be = backend
    be.attach(st, params.tables(), 0.3)
    be.build_neighbors(st)
    res = be.compute_forces(st, True, True)
    energies = [res.energy]
    ago = 0
    for step in range(1, steps + 1):
        be.initial_integrate(st, 0.005, 0.0025)
        if device_decision:
            be.neighbor_step(st, every, 0, check, 0.15)
        else:
            ago += 1
            if ago % every == 0 and (not check or be.moved_too_far(st, 0.15)):
                be.build_neighbors(st)
                ago = 0
        out = step % 10 == 0
        res = be.compute_forces(st, out, out)
        be.final_integrate(st, 0.0025)
        if out:
            energies.append(res.energy)
    be.sync_to_host(st)
    order = np.argsort(st.ids)
    return st.unwrapped()[order], np.array(energies), st


@pytest.mark.parametrize("ncell,every,check", [(4, 20, False), (3, 1, True)])
def test_nve_20_steps_tracks_cpu(ncell, every, check):
    """in.lj-like melt (fcc 0.8442, T = 1.44, rc 2.5, skin 0.3), 256 atoms (108: one cell per
    side), 20 steps: the cuda backend with the device-side rebuild decision follows the cpu
    backend to rounding."""
    st = lj_melt(ncell)
    params = lj_params(1)
    steps = 20 if every == 20 else 12  # the per-step-decision case: 12 steps keep CI short
    x0, e0, _ = run_nve(make_backend("cpu"), st, params, steps, every, check, False)
    be = CUDABackend("double", reorder_every=1)
    x1, e1, st1 = run_nve(be, st, params, steps, every, check, True)
    np.testing.assert_allclose(x1, x0, rtol=0, atol=1e-10)
    np.testing.assert_allclose(e1, e0, rtol=1e-11)
    builds, dangerous = be.neighbor_stats()
    assert builds >= 1 + (1 if every == 20 else 0)
    if be.grid.ncells > 1:  # (one cell: cell order is the storage order already)
        assert not np.array_equal(st1.ids, np.sort(st1.ids))  # the reorder did permute storage


def test_simulation_runs_cuda_backend(tmp_path):
    """The Simulation drives the cuda backend through make_backend: thermo equals cpu's."""
    import mdgpu
    script = tmp_path / "in.small"
    script.write_text("units lj\natom_style atomic\nlattice fcc 0.8442\nregion box block 0 3 0 3 0 3\n"
                      "create_box 1 box\ncreate_atoms 1 box\nmass 1 1.0\nvelocity all create 1.44 87287 loop geom\n"
                      "pair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0 2.5\nneighbor 0.3 bin\n"
                      "neigh_modify delay 0 every 5 check yes\nfix 1 all nve\nthermo 5\nrun 10\n")
    runs = [mdgpu.Simulation.from_lammps(str(script), backend=b) for b in ("cpu", "cuda")]
    for key in ("TotEng", "Press", "Temp"):
        np.testing.assert_allclose(runs[1].thermo[key], runs[0].thermo[key], rtol=1e-10)


# --- neighbour list: overflow, completeness ------------------------------------------------------
def brute_pairs(st, cutneigh):
    """Every (i, j, image) with |x_i - x_j - image L| <= cutneigh, image as an int triple."""
    L = st.box.lengths
    out = set()
    R = [int(np.ceil(cutneigh / L[d])) + 1 for d in range(3)]
    for a in range(-R[0], R[0] + 1):
        for b in range(-R[1], R[1] + 1):
            for c in range(-R[2], R[2] + 1):
                s = np.array([a, b, c]) * L
                d = st.x[:, None, :] - (st.x[None, :, :] + s)
                rsq = (d * d).sum(axis=2)
                for i, j in zip(*np.nonzero(rsq <= cutneigh * cutneigh)):
                    if not (i == j and a == b == c == 0):
                        out.add((int(st.ids[i]), int(st.ids[j]), (a, b, c)))
    return out


def listed_pairs(be, st):
    be.sync_to_host(st)
    nbr = be.nbr.copy_to_host()
    count = be.count.copy_to_host()
    g = be.grid
    out = set()
    for i in range(be.n):
        assert count[i] <= be.stride
        for k in range(count[i]):
            e = int(nbr[k, i])
            j, code = e >> g.bits, e & ((1 << g.bits) - 1)
            s = (code % g.base - g.smax, (code // g.base) % g.base - g.smax, code // g.base ** 2 - g.smax)
            out.add((int(st.ids[i]), int(st.ids[j]), s))
    return out


@pytest.mark.parametrize("case", ["fcc_two_cells_per_side", "tiny_box_below_rc"])
def test_list_overflow_is_detected_and_grown_list_is_complete(case):
    st, params = build_case(case)
    st = copy_state(st)
    be = CUDABackend("double")
    be.attach(st, params.tables(), 0.3)
    be.stride = 3  # far too short: every row overflows
    be._alloc_list()
    be.build_neighbors(st)
    assert be.list_growths == 1 and be.stride > 3
    st.wrap()
    assert listed_pairs(be, st) == brute_pairs(st, params.tables().cut_max + 0.3)


def test_overflow_on_a_device_decided_build_loses_no_pair():
    """A device-gated build overflows: forces stay exact (those rows are computed from the
    cells) before the host learns of it; the next sync grows the list."""
    st, params = build_case("fcc_two_cells_per_side")
    f0, e0, _ = cpu_forces(st, params)
    st = copy_state(st)
    be = CUDABackend("double")
    be.attach(st, params.tables(), 0.3)
    be.build_neighbors(st)
    be.stride = 5
    be._alloc_list()
    be.ctl.copy_to_device(np.where(np.arange(C.NCTL) == C.FORCE_BUILD, 1, be.ctl.copy_to_host()).astype(np.int32))
    be.neighbor_step(st, 1, 0, True, 0.15)
    res = be.compute_forces(st, True, True)
    assert be.list_growths == 0
    f = be.f.copy_to_host()[:, :be.n].T[np.argsort(be.ids.copy_to_host()[:be.n])]
    assert np.abs(f - f0).max() <= 1e-12 * np.abs(f0).max()
    assert res.energy == pytest.approx(e0, rel=1e-12)
    be.sync_to_host(st)
    assert be.list_growths == 1 and int(be.count.copy_to_host().max()) <= be.stride


def test_decide_follows_lammps_rule():
    """The device decision kernel against the host rule for every/delay/check over a
    scripted sequence of 'moved' flags."""
    k = K
    rng = np.random.default_rng(0)
    for every, delay, check in [(1, 0, 1), (2, 3, 1), (5, 0, 0), (3, 3, 1)]:
        moved = rng.random(30) < 0.4
        ctl = cuda.to_device(C.new_control())
        ago = builds = dangerous = 0
        for m in moved:
            h = ctl.copy_to_host()
            h[C.MOVED] = int(m)
            ctl.copy_to_device(h)
            launch(k.decide, 1, ctl, every, delay, check, 0)
            ago += 1
            build = False
            if ago >= delay and ago % every == 0:
                if not check:
                    build = True
                elif m:
                    build = True
                    dangerous += ago == max(every, delay)
            if build:
                ago, builds = 0, builds + 1
            h = ctl.copy_to_host()
            assert h[C.GATE_BUILD] == int(build) and h[C.AGO] == ago and h[C.MOVED] == 0
        assert h[C.BUILDS] == builds and h[C.DANGEROUS] == dangerous


def test_device_kinetic_energy_and_moved_flag():
    st = lj_melt(3)
    be = CUDABackend("double")
    be.attach(copy_state(st), lj_params(1).tables(), 0.3)
    be.build_neighbors(st)
    assert be.kinetic_energy() == pytest.approx(0.5 * (st.v ** 2).sum(), rel=1e-13)
    assert not be.moved_too_far(st, 0.15)
    be.compute_forces(st, False, False)
    be.initial_integrate(st, 0.5, 0.25)  # a huge step: atoms move far
    assert be.moved_too_far(st, 0.15)


# --- sorts and scan ---------------------------------------------------------------------------
SORT_INPUTS = {
    "random": (300, 64, lambda r, n, nc: r.integers(0, nc, n)),
    "all_in_one_cell": (200, 27, lambda r, n, nc: np.full(n, 13)),
    "most_cells_empty": (150, 900, lambda r, n, nc: r.choice([0, 451, 899], n)),
    "one_atom": (1, 8, lambda r, n, nc: np.array([5])),
    "not_block_multiple": (BLOCK + 1, 30, lambda r, n, nc: r.integers(0, nc, n)),
    "no_atoms": (0, 8, lambda r, n, nc: np.zeros(0, dtype=int)),
    "one_cell": (130, 1, lambda r, n, nc: np.zeros(n, dtype=int)),
}


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("inp", sorted(SORT_INPUTS))
def test_sort_variant_cell_membership(variant, inp):
    n, nc, gen = SORT_INPUTS[inp]
    cell_of = gen(np.random.default_rng(len(inp)), n, nc).astype(np.int32)
    cl = CellList(launch, K, n, nc, variant)
    d_cell = cuda.to_device(cell_of if n else np.zeros(1, np.int32))
    cl.run(ctl_always(), C.ALWAYS, d_cell)
    start = cl.cell_start.copy_to_host()
    atoms = cl.cell_atoms.copy_to_host()[:n]
    ref = np.concatenate([[0], np.cumsum(np.bincount(cell_of, minlength=nc))])
    np.testing.assert_array_equal(start, ref)
    assert sorted(atoms) == list(range(n))
    for c in range(nc):
        assert set(atoms[start[c]:start[c + 1]]) == set(np.flatnonzero(cell_of == c))
    if variant == "radix":  # stable: ids ascending within each cell
        np.testing.assert_array_equal(atoms, np.argsort(cell_of, kind="stable"))


def test_sorts_are_gated():
    cell_of = np.arange(10, dtype=np.int32) % 3
    for variant in VARIANTS:
        cl = CellList(launch, K, 10, 3, variant)
        cl.cell_start.copy_to_device(np.full(4, -7, dtype=np.int32))
        cl.run(ctl_always(), C.GATE_BUILD, cuda.to_device(cell_of))  # gate slot is 0
        assert (cl.cell_start.copy_to_host() == -7).all(), variant


# 3 * 512 + 5 needs the recursive level (7 tiles of 2 * BLOCK).
@pytest.mark.parametrize("n", [1, 255, 256, 257, 3 * 512 + 5])
def test_prefix_scan_equals_cumsum(n):
    data = np.random.default_rng(n).integers(0, 50, n).astype(np.int32)
    out = cuda.device_array(n + 1, dtype=np.int32)
    ScanPlan(K, n + 1, launch).run(ctl_always(), C.ALWAYS, cuda.to_device(data), n, out)
    np.testing.assert_array_equal(out.copy_to_host(), np.concatenate([[0], np.cumsum(data)]))


# --- fixes through the device group primitives -------------------------------------------------
FIX_BASE = ("units lj\natom_style atomic\nlattice fcc 0.8442\nregion box block 0 3 0 3 0 3\n"
            "create_box 1 box\ncreate_atoms 1 box\nmass 1 1.0\nvelocity all create 1.44 87287 loop geom\n"
            "pair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0 2.5\nneighbor 0.3 bin\n"
            "neigh_modify delay 0 every 20 check no\n{fix}\n"
            "thermo_style custom step temp pe etotal press ecouple\nthermo {every}\nrun {steps}\n")
FIXES = {
    "nvt": "fix 1 all nvt temp 1.5 1.5 0.5",
    "nvt_ramp_tloop": "fix 1 all nvt temp 1.5 2.0 0.3 tchain 4 tloop 2",
    "langevin_zero": "fix 1 all nve\nfix 2 all langevin 1.5 1.5 0.5 48279 zero yes",
    "rescale_momentum": "fix 1 all nve\nfix 2 all temp/rescale 2 1.0 1.0 0.02 0.5\n"
                        "fix 3 all momentum 3 linear 1 1 0 angular rescale",
}


@pytest.mark.parametrize("name", sorted(FIXES))
def test_fix_thermo_equals_cpu(tmp_path, name):
    """108 atoms, 10 steps: the cuda backend's rows equal the cpu backend's. The simulator runs
    float64, so only summation order differs (device tree sums vs numpy): 1e-10 relative
    bounds that after 10 steps of a chaotic liquid (observed ~1e-14)."""
    import mdgpu
    path = tmp_path / "in.fix"
    path.write_text(FIX_BASE.format(fix=FIXES[name], every=5, steps=10))
    runs = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    for key in ("Temp", "TotEng", "Press", "Ecouple"):
        np.testing.assert_allclose(runs[1].thermo[key], runs[0].thermo[key], rtol=1e-10, atol=1e-12)
    assert runs[0].thermo["Ecouple"][-1] != 0.0 or name == "langevin_zero"


@pytest.mark.parametrize("name", sorted(FIXES))
def test_fix_steps_move_nothing_between_host_and_device(tmp_path, monkeypatch, name):
    """No host<->device copy on a non-output step (thermo every 10: steps 1-9, 11-14), and the
    kernel launches of such a step: nve alone stays at 3 (integrate, forces, final: with check
    no the host knows the build steps, and nothing else is launched on the others)."""
    import mdgpu
    from mdgpu import simulation
    path = tmp_path / "in.fix"
    path.write_text(FIX_BASE.format(fix=FIXES[name], every=10, steps=14))
    counter = Transfers(monkeypatch)
    per_step = {}
    orig = simulation.Simulation._thermo_due

    def due(self, step, last_step):
        be = self.backend
        if step > 1 and step - 1 not in per_step:
            per_step[step - 1] = (counter.n - self._t0, be.launches - self._l0)
        self._t0, self._l0 = counter.n, be.launches
        return orig(self, step, last_step)
    monkeypatch.setattr(simulation.Simulation, "_thermo_due", due)
    monkeypatch.setattr(simulation.Simulation, "_t0", 0, raising=False)
    monkeypatch.setattr(simulation.Simulation, "_l0", 0, raising=False)
    mdgpu.Simulation.from_lammps(str(path), backend="cuda").close()
    # (transfers, launches) from one _thermo_due call to the next: the force evaluation of
    # step s-1 to the one of step s; steps 10 (output) and 11 (after it) are excluded.
    quiet = {s: v for s, v in per_step.items() if s not in (10, 11)}
    assert len(quiet) >= 9
    assert all(t == 0 for t, _ in quiet.values()), quiet
    launches = sorted({n for _, n in quiet.values()})
    print(name, "launches per non-output step:", launches)
    if name == "nvt":
        # chain program, scaled nve, forces, nve + block sums, sum + program, scale (cuda_sim_launches.py)
        assert launches == [6]


def test_nve_step_launches_at_most_four(tmp_path, monkeypatch):
    """in.lj-like settings (every 20 check no): a step without a build launches 3 kernels
    (integrate, forces, integrate: the host knows no rebuild can happen, so no decision kernel)."""
    import mdgpu
    from mdgpu import simulation
    path = tmp_path / "in.fix"
    path.write_text(FIX_BASE.format(fix="fix 1 all nve", every=100, steps=6))
    seen = []
    orig = simulation.Simulation._thermo_due

    def due(self, step, last_step):
        seen.append(self.backend.launches)
        return orig(self, step, last_step)
    monkeypatch.setattr(simulation.Simulation, "_thermo_due", due)
    mdgpu.Simulation.from_lammps(str(path), backend="cuda").close()
    assert set(np.diff(seen)) == {3}


def test_group_set_and_rotation_primitives_equal_host():
    """enforce2d's component set and momentum's rotation removal on a sub-group, device against
    the host primitives (enforce2d itself needs dimension 2)."""
    from mdgpu.backends.cpu import CPUBackend
    st = lj_melt(3)
    st.mask[::3] |= 2
    params = lj_params(1)
    out = []
    for be in (CPUBackend("double"), CUDABackend("double")):
        s = copy_state(st)
        be.attach(s, params.tables(), 0.3)
        be.build_neighbors(s)
        be.compute_forces(s, False, False)
        sc = be.scalars(np.zeros(31))
        be.group_reduce(s, 2, "mass", sc, 0)
        be.group_reduce(s, 2, "mx", sc, 13)
        from mdgpu.fix.momentum import momentum_xcm
        from mdgpu.groupmath import omega_program
        be.scalar_program(momentum_xcm, sc)
        be.group_reduce(s, 2, "angmom", sc, 16, center=28)
        be.group_reduce(s, 2, "inertia", sc, 19, center=28)
        be.scalar_program(omega_program, sc, 16)
        be.group_remove_rotation(s, 2, sc, 25)
        be.group_set(s, 2, "v", 2, 0.0)
        be.group_set(s, 2, "f", 2, 0.0)
        be.sync_to_host(s)
        o = np.argsort(s.ids)
        out.append((s.v[o], s.f[o], sc.values()[25:28].copy()))
    assert np.abs(out[0][2]).max() > 1e-3  # a real rotation was removed
    for a, b in zip(out[0], out[1]):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-13)
    assert (out[1][0][st.mask[np.argsort(st.ids)] & 2 != 0][:, 2] == 0).all()
