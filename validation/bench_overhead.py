"""Per-step overhead of the cpu backend: Loop time per step of tiny NVE runs (1 atom, 32 atoms),
compiled run segments on and off, interleaved in one process (median of the pairs).

    PYTHONPATH=. python -m validation.bench_overhead [--steps 20000] [--pairs 5]

Figure of merit: Simulation.loop_time / steps (each run's own Loop time; set-up excluded).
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


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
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
