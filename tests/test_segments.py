"""Compiled run segments of the cpu backend (mdgpu/backends/cpu/segments.py): every run must
give the per-step path's results bit for bit (thermo rows, final state, build counts), and a
fix without a compiled path must make the run fall back to the per-step path."""
import numpy as np
import pytest

import mdgpu
from mdgpu.backends.cpu import segments
from mdgpu.backends.cpu.backend import CPUBackend

BASE = """units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box {ntypes} box
create_atoms 1 box
{extra_types}
mass * 1.0
velocity all create 1.8 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify {neigh}
"""


def script(fixes, run="thermo 17\nrun 150\n", neigh="every 1 delay 0 check yes", ntypes=1, extra_types=""):
    return BASE.format(neigh=neigh, ntypes=ntypes, extra_types=extra_types) + fixes + run


def run_both(monkeypatch, text, **kw):
    """(per-step sim, segment sim) of the same script."""
    sims = []
    for enabled in (False, True):
        monkeypatch.setattr(segments, "ENABLED", enabled)
        sims.append(mdgpu.Simulation.from_string(text, backend="cpu", **kw))
    return sims


def assert_identical(a, b):
    assert list(a.thermo) == list(b.thermo)
    for k in a.thermo:
        np.testing.assert_array_equal(a.thermo[k], b.thermo[k], err_msg=k)
    assert a.step == b.step
    for name in ("positions", "velocities", "forces"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.stats.builds, a.stats.dangerous, a.stats.force_evals) == \
           (b.stats.builds, b.stats.dangerous, b.stats.force_evals)


def compiled_steps(sim):
    return getattr(sim.backend, "segment_steps", 0)


@pytest.mark.parametrize("neigh", ["every 1 delay 0 check yes", "every 2 delay 4 check yes",
                                   "every 5 delay 0 check no", "every 1 delay 0 check yes one 2000"])
def test_nve_bitwise(monkeypatch, neigh):
    a, b = run_both(monkeypatch, script("fix 1 all nve\n", neigh=neigh.replace(" one 2000", "")))
    assert_identical(a, b)
    assert compiled_steps(a) == 0
    # most steps compiled: only thermo steps and the steps that rebuild leave the segment
    assert compiled_steps(b) > 150 - 9 - b.stats.builds - 1
    assert b.stats.builds > 0


def test_nve_group_multitype_and_setforce(monkeypatch):
    # two types (the multi-type driver), nve on two groups, one of them held by setforce
    # (frozen in x and y, a small push in z)
    fixes = ("group low id <= 100\ngroup high id > 100\nvelocity low set 0.0 0.0 0.0\n"
             "fix 1 high nve\nfix 2 low nve\nfix 3 low setforce 0.0 0.0 0.02\n")
    text = script(fixes, ntypes=2)
    text = text.replace("create_atoms 1 box\n", "create_atoms 1 box basis 2 2 basis 4 2\n")
    a, b = run_both(monkeypatch, text)
    assert_identical(a, b)
    assert compiled_steps(b) > 100


def test_outputs_callback_and_end_of_step(monkeypatch, tmp_path):
    # a dump every 7 steps, momentum removal every 11, a callback every 13: segments end
    # before each of those steps and the rows, files and callbacks are the per-step path's
    fixes = f"fix 1 all nve\nfix 2 all momentum 11 linear 1 1 1\ndump d all atom 7 {tmp_path}/DUMP\n"
    seen = []
    for enabled in (False, True):
        monkeypatch.setattr(segments, "ENABLED", enabled)
        sim = mdgpu.Simulation.from_string(script(fixes.replace("DUMP", f"d{enabled}"), run="thermo 0\nrun 0\n"),
                                           backend="cpu")
        calls = []
        sim.run(120, every=13, callback=lambda s: calls.append((s.step, s.state.x.copy())))
        sim.close()
        seen.append((sim, calls))
    (a, ca), (b, cb) = seen
    assert_identical(a, b)
    assert [c[0] for c in ca] == [c[0] for c in cb] == [0] + list(range(13, 121, 13))
    for (_, xa), (_, xb) in zip(ca, cb):
        np.testing.assert_array_equal(xa, xb)
    assert (tmp_path / "dFalse").read_text() == (tmp_path / "dTrue").read_text()
    assert compiled_steps(b) > 60


def test_mixed_precision_and_threads(monkeypatch):
    # mixed precision's float32 pair drivers; and the threaded variant (2 chunks) forced
    a, b = run_both(monkeypatch, script("fix 1 all nve\n"), precision="mixed")
    assert_identical(a, b)
    assert compiled_steps(b) > 100
    monkeypatch.setattr(CPUBackend, "SERIAL_BELOW", 0)
    a, b = run_both(monkeypatch, script("fix 1 all nve\n"), threads=2)
    assert b.backend.nthreads == 2 and len(b.backend.bounds) == 3
    assert_identical(a, b)
    assert compiled_steps(b) > 100


@pytest.mark.parametrize("fixes", ["fix 1 all nve\nfix 2 all addforce 0.1 0.0 0.0\n",
                                   # fix_modify temp: the reduction goes through the compute
                                   "compute t all temp\nfix 1 all nvt temp 1.5 1.5 0.5\nfix_modify 1 temp t\n"])
def test_fix_without_compiled_path_falls_back(monkeypatch, fixes):
    a, b = run_both(monkeypatch, script(fixes))
    assert_identical(a, b)
    assert compiled_steps(b) == 0


# A hot, less dense system: many rebuilds, and with every 10 delay 10 atoms move past half
# the skin before the first allowed check (dangerous builds).
HOT = BASE.replace("lattice fcc 0.8442", "lattice fcc 0.5").replace("velocity all create 1.8", "velocity all create 3.0")


def builds_logged(tmp_path, text, tag):
    log = tmp_path / f"log.{tag}"
    sim = mdgpu.Simulation.from_string(text, backend="cpu", log=str(log))
    sim.close()
    lines = [ln for ln in log.read_text().splitlines() if ln.startswith(("Neighbor list builds", "Dangerous builds"))]
    return sim, lines


@pytest.mark.parametrize("neigh", ["every 1 delay 0 check yes", "every 10 delay 10 check yes",
                                   "every 3 delay 0 check no"])
def test_rebuilds_inside_segments_bitwise(monkeypatch, tmp_path, neigh):
    # the rebuild decision and the build itself run inside the segment: positions, velocities
    # and forces the per-step path's bit for bit, and the build counts LAMMPS prints equal
    text = HOT.format(neigh=neigh, ntypes=1, extra_types="") + "fix 1 all nve\nthermo 50\nrun 300\n"
    out = []
    for enabled in (False, True):
        monkeypatch.setattr(segments, "ENABLED", enabled)
        out.append(builds_logged(tmp_path, text, enabled))
    (a, la), (b, lb) = out
    assert_identical(a, b)
    assert la == lb and len(la) == 2
    assert b.stats.builds > 10
    # builds ran inside segments, not only at the steps a segment handed back to Python
    assert b.backend.segment_builds > b.stats.builds // 2
    if "every 10" in neigh:
        assert b.stats.dangerous > 0


def test_sort_and_tight_buffers_leave_the_build_to_python(monkeypatch):
    # a spatial sort due at a build ends the segment (the sort is Python's); buffers with no
    # headroom make the in-segment build overflow after its wrap (the Python build grows them)
    from mdgpu.backends.cpu import backend as cpu_backend

    def tight(self, name, shape, dtype):
        size = int(np.prod(shape))
        arr = self._arrays.get(name)
        if arr is None or arr.size < size or arr.dtype != dtype:
            arr = self._arrays[name] = np.empty(size, dtype=dtype)
        return arr[:size].reshape(shape)

    text = HOT.format(neigh="every 1 delay 0 check yes", ntypes=1, extra_types="") + "fix 1 all nve\nthermo 0\nrun 0\n"
    sims = []
    for enabled in (False, True):
        monkeypatch.setattr(segments, "ENABLED", enabled)
        sim = mdgpu.Simulation.from_string(text, backend="cpu")
        sim.sort_every = 40
        sim.run(120, post=False)
        inside = [getattr(sim.backend, "segment_builds", 0)]
        with monkeypatch.context() as m:
            m.setattr(cpu_backend.Buffers, "get", tight)
            sim.run(120, post=False)
        inside.append(getattr(sim.backend, "segment_builds", 0) - inside[0])
        sims.append((sim, inside))
    (a, _), (b, inside) = sims
    assert_identical(a, b)
    # each run: builds inside segments, and builds handed back (sorts due, buffers outgrown)
    assert 0 < inside[1] < b.stats.builds
    assert inside[0] > 0


@pytest.mark.parametrize("fixes", [
    "fix 1 all nvt temp 1.5 1.5 0.5\n",
    # a ramped target, a chain of 4 with 2 loops and drag, on a group beside plain nve
    "group low id <= 100\ngroup high id > 100\nfix 1 high nvt temp 1.0 2.0 0.3 tchain 4 tloop 2 drag 0.2\n"
    "fix 2 low nve\n",
    "fix 1 all nve\nfix 2 all langevin 1.5 1.5 1.0 48279\n",
    "group low id <= 100\nfix 1 all nve\nfix 2 low langevin 1.0 2.5 0.5 9731 zero yes\n"
    "fix 3 all langevin 0.5 0.5 2.0 111 zero yes\n",
])
def test_thermostats_in_segments_bitwise(monkeypatch, fixes):
    # fix nvt's chain and fix langevin's RanMars stream inside segments: the per-step bits,
    # and the chain / generator state carried back (a second run goes on from it)
    text = script(fixes, run="thermo 17\nrun 150\nrun 60\n")
    a, b = run_both(monkeypatch, text)
    assert_identical(a, b)
    for fa, fb in zip(a.fixes, b.fixes):
        for name in ("sc", "rng"):
            if hasattr(fa, name):
                np.testing.assert_array_equal(getattr(fa, name).values(), getattr(fb, name).values())
    assert compiled_steps(b) > 150


def test_compiled_sums_are_numpys():
    # the thermostat's reduction in a segment must be numpy's pairwise sum, bit for bit
    from numba import njit
    from mdgpu.backends.cpu import segment_ops
    from mdgpu import groupmath
    from mdgpu.state import State

    mvv = njit(lambda v, t, m, mask, bit: segment_ops.reduce_mvv(v, t, m, mask, bit))
    rng = np.random.default_rng(7)
    for n in (1, 7, 8, 9, 127, 128, 129, 300, 1000, 4099):
        v = rng.standard_normal((n, 3)) * 10 ** rng.uniform(-3, 3, (n, 1))
        types = rng.integers(1, 3, n).astype(np.int32)
        mask = (rng.integers(0, 4, n) | 1).astype(np.int32)
        st = State.__new__(State)
        st.v, st.types, st.mass, st.mask = v, types, np.array([0.0, 1.3, 2.7]), mask
        for bit in (1, 2):
            ref = groupmath.group_sums(st, st.in_group(bit), "mvv")[0]
            assert mvv(v, types, st.mass, mask, bit) == ref, (n, bit)


def test_blow_up_error_is_the_per_step_one(monkeypatch):
    text = script("fix 1 all nve\ntimestep 0.5\n", run="thermo 0\nrun 400\n")
    messages = []
    for enabled in (False, True):
        monkeypatch.setattr(segments, "ENABLED", enabled)
        with pytest.raises(mdgpu.MdgpuError) as err:
            mdgpu.Simulation.from_string(text, backend="cpu")
        messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert "blew up" in messages[0]


CACHE_CHILD = """
import mdgpu
from mdgpu.backends.cpu import segments
text = '''units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 1 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
fix 1 all nve
thermo 0
run 20
'''
sim = mdgpu.Simulation.from_string(text, backend="cpu", threads=1)
be = sim.backend
seg = segments.make_segment(*be.drivers[False], be.nthreads > 1)
assert be.segment_steps > 0
print("misses", sum(seg.stats.cache_misses.values()), "hits", sum(seg.stats.cache_hits.values()))
"""


def test_segment_driver_loads_from_numba_cache_in_a_new_process():
    # the segment is a closure: its cache key must pickle the same in every process
    import os
    import subprocess
    import sys
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, PYTHONPATH=root)
    out = [subprocess.run([sys.executable, "-c", CACHE_CHILD], env=env, capture_output=True, text=True, check=True,
                          cwd=root).stdout.split() for _ in range(2)]
    assert out[1][:2] == ["misses", "0"] and out[1][3] == "1", out


def test_triclinic_box_falls_back(monkeypatch):
    text = script("fix 1 all nve\n").replace("region box block 0 4 0 4 0 4", "region box prism 0 4 0 4 0 4 0.5 0 0")
    a, b = run_both(monkeypatch, text)
    assert_identical(a, b)
    assert compiled_steps(b) == 0
