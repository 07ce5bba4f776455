"""Runs a script in mdgpu defining its compute lines (and fix ave/chunk) from Python, through
the styles' own from_args/at_definition: the ``compute`` command is not on this branch yet."""
import os
import shlex

import numpy as np

import mdgpu
from mdgpu import styles
from mdgpu.lammps.lattice import Lattice


def mdgpu_with_chunks(text, tmpdir, backend="cpu"):
    plain, late, run = [], [], None
    for ln in text.splitlines():
        w = shlex.split(ln, comments=True)
        if w[:1] == ["compute"] or (w[:1] == ["fix"] and len(w) > 3 and w[3] == "ave/chunk"):
            late.append(w)
        elif w[:1] == ["run"]:
            run = int(w[1])
        else:
            plain.append(ln)
    path = os.path.join(str(tmpdir), "in.plain")
    with open(path, "w") as fh:
        fh.write("\n".join(plain) + "\nrun 0\n")
    sim = mdgpu.Simulation.from_lammps(path, backend=backend)
    lat = [ln.split() for ln in plain if ln.split()[:1] == ["lattice"]]
    spacing = Lattice.from_args(lat[-1][1:], dimension=sim.dimension, lj=True).spacing if lat else np.ones(3)
    for w in late:
        bit = sim.groups.bit(w[2])
        if w[0] == "compute":
            comp = styles.lookup("compute", w[3]).from_args(w[1], w[2], bit, w[4:], sim)
            if hasattr(comp, "at_definition"):
                comp.at_definition(sim, spacing)
            sim.computes[w[1]] = comp
        else:
            fix = styles.lookup("fix", "ave/chunk").from_args(w[1], w[2], bit, w[4:])
            fix.at_definition(sim, spacing)
            sim.fixes.append(fix)
    if run:
        sim.run(run)
    for f in sim.fixes:
        if hasattr(f, "close"):
            f.close()
    return sim
