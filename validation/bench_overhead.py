"""Per-step overhead of the cpu backend: Loop time per step of tiny NVE runs (1 atom, 32 atoms),
compiled run segments on and off, interleaved in one process (median of the pairs).

    PYTHONPATH=. python -m validation.bench_overhead [--steps 20000] [--pairs 5]
    PYTHONPATH=. python -m validation.bench_overhead --baseline /path/to/other/tree [--pairs 3]

Figure of merit: Simulation.loop_time / steps (each run's own Loop time; set-up excluded).
``--baseline TREE``: before/after instead of off/on: fresh child processes alternate this
tree's mdgpu and TREE's (each its default, segments on where it has them), warm cache.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

CASES = {
    # one atom in a large box: no neighbours, every step is pure overhead
    "1 atom": """units lj
atom_style atomic
region box block 0 10 0 10 0 10
create_box 1 box
create_atoms 1 single 5 5 5
mass 1 1.0
velocity all set 0.1 0.05 0.02
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
fix 1 all nve
thermo 0
run 0
""",
    # 32 atoms (fcc 2x2x2) of a dilute gas: a few neighbours per atom, check yes every step
    "32 atoms": """units lj
atom_style atomic
lattice fcc 0.1
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 4928459 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
fix 1 all nve
thermo 0
run 0
""",
    # 32 atoms of a cold fcc solid (T 0.01): no neighbour builds, so the step itself (with
    # ~40 pairs per atom of real pair work)
    "32 solid": None,
}
CASES["32 solid"] = CASES["32 atoms"].replace("velocity all create 1.0", "velocity all create 0.01").replace(
    "lattice fcc 0.1", "lattice fcc 0.8442")


def per_step_us(sim, steps, segments):
    """(Loop time, CPU time, neighbour builds) of one run: us per step, us per step, count."""
    from mdgpu.backends.cpu import segments as seg
    seg.ENABLED = segments
    c0 = time.process_time()
    sim.run(steps, post=False)
    cpu = time.process_time() - c0
    return 1e6 * sim.loop_time / steps, 1e6 * cpu / steps, sim.stats.builds


# One child process of the --baseline comparison: only API both trees have.
CHILD = r"""
import json, sys, time
import mdgpu
cases, steps, threads = json.loads(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
out = {}
for name, text in cases.items():
    sim = mdgpu.Simulation.from_string(text, backend="cpu", threads=threads)
    sim.run(200, post=False)
    c0 = time.process_time()
    sim.run(steps, post=False)
    out[name] = [1e6 * sim.loop_time / steps, 1e6 * (time.process_time() - c0) / steps, sim.stats.builds]
print("RESULT " + json.dumps(out))
"""


def compare_trees(baseline, steps, pairs, threads):
    """Median per-step Loop time and CPU time of this tree against ``baseline``, alternated."""
    import json
    import subprocess
    import sys
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    trees = {"this": here, "baseline": os.path.abspath(baseline)}

    def child(tree):
        env = dict(os.environ, PYTHONPATH=tree)
        out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(CASES), str(steps), str(threads)], env=env,
                             capture_output=True, text=True, check=True, cwd=tree).stdout
        return json.loads(out.split("RESULT ", 1)[1])

    print(f"load average before {os.getloadavg()}; {time.strftime('%Y-%m-%d %H:%M')}")
    for t in trees.values():
        child(t)  # warm numba's cache for each tree
    res = {k: [] for k in trees}
    for _ in range(pairs):
        for k, t in trees.items():
            res[k].append(child(t))
    for name in CASES:
        for k in trees:
            wall = [r[name][0] for r in res[k]]
            cpu = [r[name][1] for r in res[k]]
            print(f"{name:9s} {k:8s} per step: Loop time median {statistics.median(wall):8.2f} min {min(wall):8.2f} us; "
                  f"CPU time median {statistics.median(cpu):8.2f} min {min(cpu):8.2f} us; builds per run "
                  f"{res[k][0][name][2]} ({pairs} runs of {steps} steps)")
    print(f"load average after {os.getloadavg()}")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--baseline", default=None, help="another source tree: before/after instead of off/on")
    a = ap.parse_args(argv)
    if a.baseline:
        return compare_trees(a.baseline, a.steps, a.pairs, a.threads)
    import mdgpu
    print(f"load average before {os.getloadavg()}")
    for name, text in CASES.items():
        sim = mdgpu.Simulation.from_string(text, backend="cpu", threads=a.threads)
        for m in (False, True):  # warm-up: compile or load from numba's cache
            per_step_us(sim, 200, m)
        res = {False: [], True: []}
        for _ in range(a.pairs):
            for m in (False, True):
                res[m].append(per_step_us(sim, a.steps, m))
        for m in (False, True):
            wall = [r[0] for r in res[m]]
            cpu = [r[1] for r in res[m]]
            print(f"{name:9s} segments={'on ' if m else 'off'} per step: Loop time median {statistics.median(wall):8.2f} "
                  f"min {min(wall):8.2f} us; CPU time median {statistics.median(cpu):8.2f} min {min(cpu):8.2f} us; "
                  f"builds per run {res[m][0][2]} ({len(wall)} runs of {a.steps} steps)")
    print(f"load average after {os.getloadavg()}")


if __name__ == "__main__":
    main()
