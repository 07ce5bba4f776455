"""Freeze the lj/cut forces, energy and virial of the kernels before the pair-style seam.

Run once, with the code of commit 9ed9208 (mdgpu.potentials.LJParameters, cpu/lj.py,
cpu/lj32.py, the reference backend's lj_pair_terms), from the repository root:

    PYTHONPATH=$PWD python tests/data/make_frozen_forces.py

It writes tests/data/frozen_forces.npz: per configuration the inputs (box, positions, types,
pair settings) and per backend/precision the outputs. tests/test_pair_frozen.py rebuilds each
configuration with today's code and asserts the same numbers (bit for bit in double).
The script is kept as the record of how the file was made; it does not run on later code.
"""
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from lj_systems import fcc, make_state, random_gas  # noqa: E402

from mdgpu.backends import make_backend  # noqa: E402
from mdgpu.potentials import LJParameters  # noqa: E402

RUNS = [("reference", "double"), ("cpu", "double"), ("cpu", "mixed"), ("cpu", "single")]


def configurations():
    """(name, L, x, types, ntypes, pair spec). The spec is plain data: global cutoff, mix,
    shift and the set pairs (i, j, eps, sigma, cut or None)."""
    rng = np.random.default_rng(20261216)
    out = []
    a = (4.0 / 0.8442) ** (1.0 / 3.0)
    x = fcc((4, 4, 4), a, 0.05, rng)
    L = np.full(3, 4 * a)
    for shift in (False, True):
        out.append((f"one_type_shift{int(shift)}", L, x, np.ones(len(x), int), 1,
                    dict(rc=2.5, mix="geometric", shift=shift, pairs=[(1, 1, 1.0, 1.0, None)])))
    x = random_gas(rng, 150, np.array([6.0, 6.5, 7.0]), rmin=0.8)
    types = rng.integers(1, 4, len(x))
    for mix, shift in (("geometric", False), ("arithmetic", True), ("sixthpower", False)):
        pairs = [(1, 1, 1.0, 1.0, 2.5), (2, 2, 0.6, 1.15, 2.2), (3, 3, 1.3, 0.9, 2.7), (1, 3, 0.8, 0.95, 2.4)]
        out.append((f"three_types_{mix}_shift{int(shift)}", np.array([6.0, 6.5, 7.0]), x, types, 3,
                    dict(rc=2.5, mix=mix, shift=shift, pairs=pairs)))
    # A box shorter than the cutoff: every atom sees several images of itself and of the others.
    x = random_gas(rng, 6, np.array([1.9, 2.1, 2.3]), rmin=0.9)
    types = np.array([1, 2, 1, 2, 2, 1])
    out.append(("small_box_images", np.array([1.9, 2.1, 2.3]), x, types, 2,
                dict(rc=2.8, mix="geometric", shift=True, pairs=[(1, 1, 1.0, 1.0, None), (2, 2, 0.5, 1.1, 2.5)])))
    x = random_gas(rng, 5, np.array([1.8, 1.8, 1.8]), rmin=0.95)
    out.append(("small_box_one_type", np.array([1.8, 1.8, 1.8]), x, np.ones(5, int), 1,
                dict(rc=2.5, mix="geometric", shift=False, pairs=[(1, 1, 1.0, 1.0, None)])))
    return out


def main():
    data = {}
    meta = []
    for name, L, x, types, ntypes, spec in configurations():
        st = make_state(L, x, types, ntypes)
        p = LJParameters(ntypes, spec["rc"])
        p.mix, p.shift = spec["mix"], spec["shift"]
        for i, j, e, s, c in spec["pairs"]:
            p.set(i, j, e, s, c)
        data[f"{name}/L"] = np.asarray(L, float)
        data[f"{name}/x"] = np.asarray(x, float)
        data[f"{name}/types"] = np.asarray(types, np.int64)
        for backend, prec in RUNS:
            be = make_backend(backend, prec)
            s2 = make_state(L, x, types, ntypes)
            s2.f = np.zeros_like(s2.x)
            be.attach(s2, p.tables(), 0.3)
            be.build_neighbors(s2)
            r = be.compute_forces(s2, True, True)
            order = np.argsort(s2.ids)
            data[f"{name}/{backend}/{prec}/f"] = s2.f[order].copy()
            data[f"{name}/{backend}/{prec}/energy"] = np.float64(r.energy)
            data[f"{name}/{backend}/{prec}/virial"] = np.asarray(r.virial, float)
        meta.append(dict(name=name, ntypes=ntypes, **spec))
    data["meta"] = np.array(json.dumps(meta))
    np.savez_compressed(os.path.join(HERE, "frozen_forces.npz"), **data)
    print(f"wrote {len(meta)} configurations x {len(RUNS)} runs")


if __name__ == "__main__":
    main()
