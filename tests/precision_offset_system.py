"""The offset test's system (tests/test_precision_offset.py, tests/cuda_sim_precision.py): an
fcc LJ liquid written as a data file whose box starts at ``offset`` in x, y and z, the same
atoms relative to the box at every offset (positions and velocities from a fixed seed)."""
import numpy as np

DENSITY = 0.8442


def data_text(cells, offset, seed=4321, temperature=1.44):
    """LAMMPS data file of 4 cells^3 atoms; positions = offset + the same relative ones."""
    a = (4.0 / DENSITY) ** (1.0 / 3.0)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    g = np.arange(cells)
    cell = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    rel = ((cell[:, None, :] + basis[None]) * a).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    rel = rel + rng.uniform(-0.05, 0.05, rel.shape)  # off the lattice: forces from step 0
    v = rng.normal(0.0, np.sqrt(temperature), rel.shape)
    v -= v.mean(axis=0)
    L = cells * a
    rel %= L
    lines = ["offset test", "", f"{len(rel)} atoms", "1 atom types", ""]
    r = lambda value: repr(float(value))  # noqa: E731  (shortest round-trip digits)
    lines += [f"{r(offset)} {r(offset + L)} {d}lo {d}hi" for d in "xyz"]
    lines += ["", "Masses", "", "1 1.0", "", "Atoms # atomic", ""]
    lines += [f"{i + 1} 1 {r(offset + p[0])} {r(offset + p[1])} {r(offset + p[2])}" for i, p in enumerate(rel)]
    lines += ["", "Velocities", ""]
    lines += [f"{i + 1} {r(u[0])} {r(u[1])} {r(u[2])}" for i, u in enumerate(v)]
    return "\n".join(lines) + "\n"


def script(data_path, steps, thermo, extra=""):
    return f"""
units lj
atom_style atomic
read_data {data_path}
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{extra}
thermo {thermo}
thermo_style custom step temp pe etotal
run {steps}
"""
