"""Memory estimate against the measured peak (issue 16, acceptance 4).

For LJ fcc systems of 4000, 32000 and 256000 atoms (cpu backend, double), each in a fresh
child process: a 4000-atom warm-up run first (kernels compiled or loaded, so the figures are the
run's arrays, not the compiler's), then the measured script (create_box, create_atoms, a 20-step
run). Printed per size: mdgpu.memory's estimate (the larger of create_atoms' and the run's), the
tracemalloc peak of the measured script (numpy's allocations are traced), the rise of VmHWM
(/proc/self/status) over the RSS before it, and estimate / tracemalloc peak (acceptance: within
0.5 .. 2). Usage: PYTHONPATH=. python validation/memory_estimate.py [N_CELLS ...]
"""
import json
import os
import subprocess
import sys

CHILD = r"""
import json, sys, tracemalloc
import mdgpu
from mdgpu import memory
def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) * 1024
def script(cells, steps):
    return (f"units lj\nlattice fcc 0.8442\nregion b block 0 {cells} 0 {cells} 0 {cells}\ncreate_box 1 b\n"
            "create_atoms 1 box\nmass 1 1.0\npair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\n"
            f"velocity all create 1.44 87287 loop geom\nfix 1 all nve\nthermo 10\nrun {steps}\n")
cells = int(sys.argv[1])
mdgpu.Simulation.from_string(script(10, 5), backend="cpu")  # the multi-threaded path, as the measured runs
rss0 = status("VmRSS:")
tracemalloc.start()
sim = mdgpu.Simulation.from_string(script(cells, 20), backend="cpu")
cur, peak = tracemalloc.get_traced_memory()
tracemalloc.stop()
hwm = status("VmHWM:")
st = sim.state
parts = memory.run_bytes("cpu", "double", st.natoms, st.ntypes, st.box,
                         float(sim.tables.cut_max) + sim.neighbor.skin, sim.backend.nthreads)
lattice = memory.lattice_bytes(4 * (cells + 3) ** 3)
print(json.dumps({"natoms": st.natoms, "run_estimate": parts["total"], "lattice_estimate": lattice,
                  "parts": parts, "tracemalloc_peak": peak, "rss_rise": hwm - rss0,
                  "memory_bytes": sim.backend.memory_bytes(st)}))
"""


def main(argv):
    sizes = [int(a) for a in argv] or [10, 20, 40]  # 4000, 32000, 256000 atoms
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    print(f"{'atoms':>8} {'estimate MB':>12} {'tracemalloc MB':>15} {'RSS rise MB':>12} {'est/peak':>9}")
    ok = True
    for cells in sizes:
        out = subprocess.run([sys.executable, "-c", CHILD, str(cells)], env=env, capture_output=True, text=True,
                             check=True).stdout.strip().splitlines()[-1]
        r = json.loads(out)
        est = max(r["run_estimate"], r["lattice_estimate"])
        ratio = est / r["tracemalloc_peak"]
        ok &= 0.5 <= ratio <= 2.0
        print(f"{r['natoms']:>8} {est / 1e6:>12.1f} {r['tracemalloc_peak'] / 1e6:>15.1f} {r['rss_rise'] / 1e6:>12.1f} "
              f"{ratio:>9.2f}   run parts MB: " +
              ", ".join(f"{k} {v / 1e6:.1f}" for k, v in r["parts"].items()))
    print("within 2x" if ok else "NOT within 2x")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
