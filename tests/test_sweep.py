"""Scale-out: ``mdgpu.sweep`` on Dask (a LocalCluster, a real TCP scheduler with dask-worker
processes, a worker killed mid-sweep, an interrupted sweep resumed) and ``mdgpu run --engine
lammps`` (MPI ranks against serial LAMMPS, ``--check`` passing and refusing).

Sweeps are tiny (108 atoms, 200 steps, at most 2 workers): the machine has 2 cores."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import INPUTS, TEST_INPUTS, lammps_run, write
import mdgpu
from mdgpu.cli import main as cli_main
from mdgpu.lammps_engine import check_script_text, read_log_thermo
from mdgpu.sweep import parse_values
from mdgpu.sweep.grid import run_key

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ISOTHERM = os.path.join(TEST_INPUTS, "in.isotherm")
GRID = {"rho": "0.7:0.9:3", "seed": "1,2"}
# What must be identical between two sweeps of the same runs (not where or how long they ran).
RUN_COLUMNS = ["rho", "seed", "status", "backend", "n_rows"] + [
    c + e for c in ("Temp", "PotEng", "TotEng", "Press") for e in ("", "_err")]
ENV = {**os.environ, "PYTHONPATH": ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _records(table):
    return table.to_dict("records") if hasattr(table, "to_dict") else list(table)


# --- values, keys --------------------------------------------------------------------------
def test_sweep_values():
    assert parse_values("0.7:1.3:7") == ["0.7", "0.8", "0.9", "1", "1.1", "1.2", "1.3"]
    assert parse_values("1,2,3") == ["1", "2", "3"]
    assert parse_values(["0:1:2", "5"]) == ["0", "1", "5"]
    assert parse_values("lj/cut") == ["lj/cut"]
    for bad, msg in (("1:2", "sweep range '1:2' is not a:b:n"), ("0:1:0", "sweep range '0:1:0' needs n >= 1"),
                     ("a:b:3", "sweep range 'a:b:3' is not a:b:n (numbers, n an integer)"),
                     ("1,,2", "sweep value list '1,,2' has an empty entry")):
        with pytest.raises(mdgpu.MdgpuError) as err:
            parse_values(bad)
        assert str(err.value) == msg


def test_run_key_depends_on_script_variables_and_backend():
    k = run_key("run 10", {"T": "1"}, "cpu/double")
    assert k == run_key("run 10", {"T": "1"}, "cpu/double")
    assert len({k, run_key("run 11", {"T": "1"}, "cpu/double"), run_key("run 10", {"T": "2"}, "cpu/double"),
                run_key("run 10", {"T": "1"}, "cuda/double")}) == 4


def test_gpu_resource_only_where_workers_advertise_one():
    """One run per GPU: the tasks ask for a GPU only when some worker has the resource (a task
    asking for a resource no worker has would wait forever)."""
    from mdgpu.sweep.runner import task_resources

    class Fake:
        def __init__(self, *resources):
            self.info = {"workers": {f"tcp://w{k}": {"resources": r} for k, r in enumerate(resources)}}

        def scheduler_info(self):
            return self.info
    assert task_resources(Fake({}, {"GPU": 1}), "cuda") == {"GPU": 1}
    assert task_resources(Fake({}, {"GPU": 1}), "auto") == {"GPU": 1}
    assert task_resources(Fake({}, {"GPU": 1}), "cpu") is None
    assert task_resources(Fake({}, {}), "cuda") is None


def test_cluster_slurm_without_jobqueue_is_one_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    try:
        import dask_jobqueue  # noqa: F401
        pytest.skip("dask-jobqueue is installed")
    except ImportError:
        pass
    rc = cli_main(["sweep", ISOTHERM, "-var", "rho", "0.8", "--cluster", "slurm", "--out", str(tmp_path)])
    assert rc == 1
    assert capsys.readouterr().err == "ERROR: mdgpu: --cluster slurm needs dask-jobqueue: pip install 'mdgpu[jobqueue]'\n"


# --- a real scheduler and workers on localhost TCP -----------------------------------------
class TcpCluster:
    """``dask scheduler`` + ``dask worker`` processes (no nanny: a killed worker stays dead)."""

    def __init__(self, tmp, nworkers=2):
        self.tmp = tmp
        sched_file = str(tmp / "scheduler.json")
        dask = [sys.executable, "-m", "dask"]
        self.procs = [subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                               "--scheduler-file", sched_file], env=ENV, cwd=tmp,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        self.address, t0 = None, time.time()
        while self.address is None and time.time() - t0 < 60:
            try:
                with open(sched_file) as fh:
                    self.address = json.load(fh)["address"]
            except (OSError, ValueError, KeyError):  # not written yet, or half written
                time.sleep(0.1)
        assert self.address.startswith("tcp://127.0.0.1:")
        self.workers = [subprocess.Popen(dask + ["worker", self.address, "--nthreads", "1", "--no-nanny",
                                                 "--no-dashboard", "--name", f"w{k}"], env=ENV, cwd=tmp,
                                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                        for k in range(nworkers)]
        self.procs += self.workers
        from distributed import Client
        with Client(self.address, timeout="60s") as c:
            c.wait_for_workers(nworkers, timeout=120)

    def close(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.fixture(scope="module")
def tcp_cluster(tmp_path_factory):
    pytest.importorskip("distributed")
    c = TcpCluster(tmp_path_factory.mktemp("tcp"))
    yield c
    c.close()


def _by_hand(rho, seed):
    """The same run in this process (no Dask), averaged here: the oracle of one table row."""
    sim = mdgpu.Simulation.from_lammps(ISOTHERM, variables={"rho": rho, "seed": seed}, backend="cpu", threads=1)
    rows = {k: np.asarray(v)[1:] for k, v in sim.thermo_runs[-1].items()}
    sim.close()
    # 20 rows after the first, 5 contiguous blocks of 4 (stats.py's stated method)
    blocks = rows["Press"].reshape(5, 4).mean(axis=1)
    return rows["Press"].mean(), blocks.std(ddof=1) / np.sqrt(5)


@pytest.mark.slow
def test_isotherm_local_cluster_equals_tcp_scheduler(tmp_path, tcp_cluster):
    """Acceptance 1: 3 densities x 2 seeds on a LocalCluster (2 worker processes) and on a real
    scheduler + 2 dask-worker processes over TCP: identical per-run results."""
    local = mdgpu.sweep(ISOTHERM, GRID, workers=2, out=str(tmp_path / "local"), backend="cpu", echo=None)
    tcp = mdgpu.sweep(ISOTHERM, GRID, client=tcp_cluster.address, out=str(tmp_path / "tcp"), backend="cpu", echo=None)
    a, b = _records(local), _records(tcp)
    assert [(r["rho"], r["seed"]) for r in a] == [(0.7, 1), (0.7, 2), (0.8, 1), (0.8, 2), (0.9, 1), (0.9, 2)]
    assert all(r["status"] == "ok" and r["executed"] for r in a + b)
    assert [{c: r[c] for c in RUN_COLUMNS} for r in a] == [{c: r[c] for c in RUN_COLUMNS} for r in b]
    assert {r["pid"] for r in b} <= {p.pid for p in tcp_cluster.workers}  # ran in the dask-worker processes
    mean, err = _by_hand("0.8", "2")
    assert a[3]["Press"] == pytest.approx(mean, rel=1e-12)
    assert a[3]["Press_err"] == pytest.approx(err, rel=1e-9)
    out = tmp_path / "local"
    saved = json.loads((out / "results.json").read_text())
    assert [r["Press"] for r in saved["runs"]] == [r["Press"] for r in a]
    assert (out / "results.csv").read_text().splitlines()[0].startswith("rho,seed,status,")
    assert len((out / "results.csv").read_text().splitlines()) == 7
    assert (out / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_failed_run_is_reported_and_the_others_kept(tmp_path, tcp_cluster):
    script = ISOTHERM
    t = _records(mdgpu.sweep(script, {"rho": "0.8,-1"}, client=tcp_cluster.address, out=str(tmp_path / "o"),
                             backend="cpu", echo=None))
    assert [r["status"] for r in t] == ["ok", "failed"]
    assert "lattice" in t[1]["error"] and "\n" not in t[1]["error"]
    assert np.isfinite(t[0]["Press"])
    # a failed run is not a finished one: the rerun tries it again, the ok one is skipped
    t2 = _records(mdgpu.sweep(script, {"rho": "0.8,-1"}, client=tcp_cluster.address, out=str(tmp_path / "o"),
                              backend="cpu", echo=None))
    assert [r["executed"] for r in t2] == [False, True]


def _attempts(run_dir):
    p = os.path.join(run_dir, "attempts")
    return open(p).read().splitlines() if os.path.exists(p) else []


@pytest.mark.slow
def test_worker_killed_mid_sweep_the_task_reruns(tmp_path):
    """Acceptance 2a: SIGKILL one of two dask-worker processes while it runs a task: the
    scheduler reruns the task on the other worker and the sweep completes with every run."""
    cluster = TcpCluster(tmp_path)
    try:
        out = tmp_path / "out"
        grid = {"rho": "0.8,0.9", "seed": "1,2", "steps": "2000"}
        box = {}
        th = threading.Thread(target=lambda: box.setdefault("t", mdgpu.sweep(
            ISOTHERM, grid, client=cluster.address, out=str(out), backend="cpu", echo=None)))
        th.start()
        victim, t0, killed_in = cluster.workers[0], time.time(), None
        while killed_in is None and time.time() - t0 < 120 and th.is_alive():
            for d in (out / "runs").glob("*") if (out / "runs").exists() else ():
                started = _attempts(str(d))
                if started and started[-1].split()[1] == str(victim.pid) and not (d / "result.json").exists():
                    victim.kill()
                    killed_in = d
                    break
            time.sleep(0.005)
        th.join(300)
        assert killed_in is not None, "no task seen running on the victim worker"
        rows = _records(box["t"])
        assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
        again = _attempts(str(killed_in))
        assert len(again) == 2 and again[1].split()[1] == str(cluster.workers[1].pid)
        assert victim.wait(10) == -signal.SIGKILL
    finally:
        cluster.close()


@pytest.mark.slow
def test_interrupted_sweep_resumes_and_skips_finished_runs(tmp_path, tcp_cluster):
    """Acceptance 2b: Ctrl-C the client (SIGINT to ``mdgpu sweep``) after the two short runs
    finished; the rerun executes only the two others."""
    out = tmp_path / "out"
    argv = ["sweep", ISOTHERM, "-var", "steps", "100,2000", "-var", "seed", "1,2", "--workers", "2",
            "--backend", "cpu", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "mdgpu"] + argv, env=ENV, cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    t0 = time.time()
    while time.time() - t0 < 120 and proc.poll() is None:
        if len(list(out.glob("runs/*/result.json"))) >= 2:
            proc.send_signal(signal.SIGINT)
            break
        time.sleep(0.005)
    said = proc.communicate(timeout=120)[0]
    assert proc.returncode == 130, said
    assert "ERROR: mdgpu: interrupted by SIGINT" in said
    finished = sorted(p.parent.name for p in out.glob("runs/*/result.json"))
    assert len(finished) == 2
    t = _records(mdgpu.sweep(ISOTHERM, {"steps": "100,2000", "seed": "1,2"}, client=tcp_cluster.address,
                             out=str(out), backend="cpu", echo=None))
    # Which two finished first depends on the scheduler (usually the short ones): the rerun
    # executes exactly the two that had not finished, and skips the finished ones.
    assert sum(r["executed"] for r in t) == 2
    assert sorted(r["key"] for r in t if not r["executed"]) == finished
    assert all(r["status"] == "ok" for r in t)
    for key in finished:  # not started again
        assert len(_attempts(str(out / "runs" / key))) == 1


# --- LAMMPS under MPI ------------------------------------------------------------------------
def _short_lj(tmp_path):
    text = open(os.path.join(INPUTS, "in.lj")).read().replace("run             100", "thermo 10\nrun 40")
    return write(tmp_path, text, "in.lj_short"), text


def _rows(t):
    return [tuple(t[c][i] for c in t) for i in range(len(t["Step"]))]


@pytest.mark.slow
def test_engine_lammps_two_ranks_rows_equal_serial_lammps(tmp_cwd, capfd):
    tmp_path = tmp_cwd
    """Acceptance 3a: 2 MPI ranks (mpiexec -n 2 lmp) print the serial LAMMPS rows."""
    path, text = _short_lj(tmp_path)
    serial_log = str(tmp_path / "log.serial")
    lammps_run(text, log=serial_log).close()
    rc = cli_main(["run", path, "--engine", "lammps", "--np", "2", "--log", "log.np2"])
    said = capfd.readouterr().out
    assert rc == 0
    assert "Loop time of" in said and "on 2 procs for 40 steps with 32000 atoms" in said  # streamed, 2 ranks
    assert "LAMMPS exit status 0: 1 run(s), 5 thermo rows" in said
    ours, ref = read_log_thermo("log.np2"), read_log_thermo(serial_log)
    assert len(ref) == 1 and len(ref[0]["Step"]) == 5
    assert _rows(ours[0]) == _rows(ref[0])
    from mdgpu.lammps_engine import LammpsRun
    res = LammpsRun(0, "log.np2", "final.data", [])
    np.testing.assert_array_equal(res.ids, np.arange(1, 32001))
    assert res.thermo["Temp"][-1] == float(ref[0]["Temp"][-1])


def test_check_script_cuts_the_first_run():
    text = "variable n index 500\nunits lj\nthermo 100\nrun ${n} post no # long\nrun 1000\n"
    assert check_script_text(text, 20) == (
        'variable n index 500\nunits lj\nthermo 100\n'
        'variable mdgpu_check_n equal "(${n}<20)*(${n})+(${n}>=20)*20"\nthermo 1\nrun ${mdgpu_check_n} post no\n')


@pytest.mark.slow
def test_check_passes_on_in_lj(tmp_cwd, capfd):
    tmp_path = tmp_cwd
    """Acceptance 3b: --check 20 on (a short copy of) in.lj: both engines agree row by row."""
    path, _ = _short_lj(tmp_path)
    rc = cli_main(["run", path, "--engine", "lammps", "--np", "2", "--check", "20", "--screen", "none",
                   "--data", "none"])
    said = capfd.readouterr().out
    assert rc == 0
    assert said.splitlines()[0] == "--check 20: LAMMPS and mdgpu agree on 21 thermo rows (rtol 1e-06)"


LOOP_LOCAL = """
units lj
lattice fcc 0.8442
region box block 0 8 0 8 0 8
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop local
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
thermo 10
run 200
"""


@pytest.mark.slow
def test_check_refuses_where_the_engines_disagree(tmp_cwd, capfd):
    tmp_path = tmp_cwd
    """Acceptance 3c: ``velocity ... loop local`` draws each rank's atoms from its own stream:
    under 2 MPI ranks LAMMPS starts from other velocities than one process does (mdgpu is one
    process). --check refuses with the first differing row; with --np 1 it passes."""
    path = write(tmp_path, LOOP_LOCAL)
    rc = cli_main(["run", path, "--engine", "lammps", "--np", "2", "--check", "20", "--screen", "none"])
    out, err = capfd.readouterr()
    assert rc == 1
    lines = err.splitlines()
    assert len(lines) == 3
    assert lines[0].startswith("ERROR: mdgpu: --check 20: LAMMPS and mdgpu disagree at step 1 (")
    assert lines[0].endswith("): the script does not mean the same in both engines")
    assert lines[1].startswith("  LAMMPS: Step 1 Temp ") and lines[2].startswith("  mdgpu:  Step 1 Temp ")
    assert not os.path.exists("log.lammps")  # refused before the real run
    rc = cli_main(["run", path, "--engine", "lammps", "--np", "1", "--check", "20", "--screen", "none",
                   "--data", "none"])
    assert rc == 0
    assert capfd.readouterr().out.splitlines()[0] == \
        "--check 20: LAMMPS and mdgpu agree on 21 thermo rows (rtol 1e-06)"
