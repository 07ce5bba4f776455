"""Launches per step of the cuda backend under the CUDA simulator (run by
test_cuda_simulator.py): a step that cannot rebuild launches only what it needs (the host
schedules rebuilds from every/delay and, with check yes, one MOVED read per check step), and
that host schedule builds on exactly the steps the device-side decision did; recorded run
segments (CUDA graphs on a GPU) give the per-step results, and a failed capture falls back;
a thermo row of device sums copies no per-atom state. 32 atoms."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402
from cuda_helpers import copy_state, fcc, lj_params, make_state  # noqa: E402
from mdgpu.backends.cuda import CUDABackend  # noqa: E402

BASE = """units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every {every} check {check}
{fix}
thermo 100
"""
FIXES = {"nve": "fix 1 all nve", "langevin": "fix 1 all nve\nfix 2 all langevin 1.44 1.44 0.5 48279",
         "nvt": "fix 1 all nvt temp 1.44 1.44 0.5"}
# target launches on a step that does not rebuild and prints nothing (issue 17)
TARGET = {"nve": 4, "langevin": 6, "nvt": 6}


def step_launches(fix, every, check, steps=6):
    """[(kernel, arguments) launched] per step of a short run but its last, and whether the
    step rebuilt."""
    sim = mdgpu.Simulation.from_string(BASE.format(every=every, check=check, fix=FIXES[fix]), backend="cuda")
    be = sim.backend
    be.check_read = True  # check yes: the host reads MOVED at check steps (see backend.neighbor_step)
    be.launch_log = []
    rows = []

    def cb(s):
        rows.append((list(be.launch_log), be._builds))
        be.launch_log.clear()
    sim.run(steps, every=1, callback=cb)
    out = [(log, b1 != b0) for (_, b0), (log, b1) in zip(rows, rows[1:])]
    sim.close()
    return out[:-1]  # the run's last step prints thermo (energy, virial, temperature)


@pytest.mark.parametrize("fix,every,check", [("nve", 1, "yes"), ("nve", 20, "no"), ("langevin", 1, "yes"),
                                             ("langevin", 20, "no"), ("nvt", 1, "yes"), ("nvt", 20, "no")])
def test_launches_per_non_rebuild_step(fix, every, check):
    steps = step_launches(fix, every, check, steps=5)
    quiet = [log for log, rebuilt in steps if not rebuilt]
    assert quiet, "every step rebuilt"
    for log in quiet:
        print(fix, every, check, len(log), "launches:", ", ".join(f"{k}({n} args)" for k, n in log))
        assert len(log) <= TARGET[fix], log


def test_host_schedule_builds_where_the_device_decided():
    """every 2 delay 4 check yes, then every 3 check no: the host-scheduled rebuilds (no
    launch on steps that cannot rebuild) give the same positions and build / dangerous counts
    as the device-gated decision (the previous path, kept for graph capture)."""
    rng = np.random.default_rng(5)
    L = 2 * 1.6796
    x = np.mod(fcc((2, 2, 2), 1.6796, 0.0, rng), L)
    st0 = make_state([L] * 3, x, np.ones(len(x), dtype=int), 1, masses=[1.0])
    st0.v = rng.normal(0, 2.5, x.shape)  # hot: several builds in 12 steps
    params = lj_params(1)
    for every, delay, check in ((2, 4, True), (3, 0, False)):
        res = []
        for gated in (False, True):
            st = copy_state(st0)
            be = CUDABackend("double", reorder_every=2)
            be.attach(st, params.tables(), 0.3)
            be.build_neighbors(st)
            be.compute_forces(st, False, False)
            be.gated = gated
            be.check_read = not gated
            launches = 0
            for _ in range(12):
                be.initial_integrate(st, 0.005, 0.0025)
                l0 = be.launches
                be.neighbor_step(st, every, delay, check, 0.15)
                launches += be.launches - l0
                be.compute_forces(st, False, False)
                be.final_integrate(st, 0.0025)
            be.sync_to_host(st)
            res.append((st.unwrapped()[np.argsort(st.ids)], be.neighbor_stats(), launches))
        (x_host, stats_host, n_host), (x_dev, stats_dev, n_dev) = res
        assert stats_host == stats_dev and stats_host[0] > 2, (stats_host, stats_dev)
        np.testing.assert_array_equal(x_host, x_dev)
        assert n_host < n_dev  # the host schedule skipped the decide / gated launches


class NumbaReplay:
    """Stands in for the driver graph under the simulator: replays the recorded launches."""

    def __init__(self, records):
        from mdgpu.backends.cuda.precision import BLOCK
        self.records, self.block = records, BLOCK

    def launch(self):
        for kernel, nb, args in self.records:
            kernel[nb, self.block](*args)


GRAPH_RUN = BASE.replace("thermo 100", "fix 2 all setforce NULL NULL 0.0\nthermo 4\n"
                                       "thermo_style custom step temp pe press")


def graph_run(tmp_path, monkeypatch, every, check, builder, name):
    from mdgpu.backends.cuda import graphs
    monkeypatch.setattr(graphs, "REQUIRE_DRIVER", False)
    monkeypatch.setattr(graphs, "ENABLED", builder is not None)
    if builder is not None:
        monkeypatch.setattr(graphs, "build_graph", builder)
    log = tmp_path / f"{name}.log"
    sim = mdgpu.Simulation.from_string(GRAPH_RUN.format(every=every, check=check, fix=FIXES["nve"]) + "run 8\n",
                                       backend="cuda", log=str(log))
    out = (sim.thermo, sim.positions, sim.backend.neighbor_stats(), sim.backend.last_segments)
    sim.close()
    return out + (log.read_text(),)


@pytest.mark.parametrize("every,check", [(1, "yes"), (3, "no")])
def test_graph_segments_replay_the_per_step_results(tmp_path, monkeypatch, every, check):
    """fix nve + setforce, thermo every 4: steps 1-3 and 5-7 run as recorded segments (a
    replay of the recorded launches here, a CUDA graph on a GPU); thermo, positions and build
    counts equal the per-step run's, and a configuration seen before is replayed, not recorded."""
    th0, x0, nb0, none, _ = graph_run(tmp_path, monkeypatch, every, check, None, "steps")
    assert none is None
    th1, x1, nb1, seg, text = graph_run(tmp_path, monkeypatch, every, check, NumbaReplay, "graph")
    assert seg is not None and seg.failed is None and seg.replays == 2
    assert seg.captures < seg.replays or every == 3  # every 3: the rebuild phase differs per segment
    assert "cuda launches: graph segments" in text
    for key in th0:
        np.testing.assert_array_equal(th1[key], th0[key])
    np.testing.assert_array_equal(x1, x0)
    assert nb1 == nb0


def test_graph_capture_failure_falls_back(tmp_path, monkeypatch):
    """A capture that fails (forced here) leaves the steps to the per-step path, same results,
    and the log says so."""
    def broken(records):
        raise RuntimeError("forced capture failure")
    th0, x0, _, _, _ = graph_run(tmp_path, monkeypatch, 1, "yes", None, "steps")
    th1, x1, _, seg, text = graph_run(tmp_path, monkeypatch, 1, "yes", broken, "broken")
    assert seg.failed == "RuntimeError: forced capture failure" and seg.replays == 0
    assert "graph capture failed (RuntimeError: forced capture failure); numba launches" in text
    for key in th0:
        np.testing.assert_array_equal(th1[key], th0[key])
    np.testing.assert_array_equal(x1, x0)


THERMO_RUN = BASE.replace("thermo 100", "compute vmax all reduce max vx\nthermo {thermo}\n"
                                        "thermo_style custom step temp pe press{extra}\nrun 6\n")


@pytest.mark.parametrize("extra,rows_copy", [("", False), (" f_1", False), (" c_vmax", True)])
def test_thermo_rows_of_device_sums_copy_no_state(monkeypatch, extra, rows_copy):
    """fix nvt, step temp pe press (and f_1, the chain's energy) printed every 2 steps copy
    the whole state to the host as often as with rows at the run's start and end only (thermo
    100): no copy for the rows between; a keyword that reads per-atom host state (c_vmax, a
    compute reduce of the velocities) copies at those rows. The rows equal the cpu backend's."""
    from mdgpu.backends.cuda import CUDABackend
    calls = []
    orig = CUDABackend.sync_to_host

    def counted(self, state):
        calls.append(self.n)
        return orig(self, state)
    monkeypatch.setattr(CUDABackend, "sync_to_host", counted)
    copies = []
    for thermo in (2, 100):
        calls.clear()
        text = THERMO_RUN.format(every=1, check="yes", fix=FIXES["nvt"], extra=extra, thermo=thermo)
        gpu = mdgpu.Simulation.from_string(text, backend="cuda")
        gpu.close()
        copies.append(len(calls))
        if thermo == 2:
            cpu = mdgpu.Simulation.from_string(text, backend="cpu")
            cpu.close()
            assert len(gpu.thermo["Step"]) == 4
            for key in cpu.thermo:
                np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    assert (copies[0] > copies[1]) if rows_copy else (copies[0] == copies[1]), copies
