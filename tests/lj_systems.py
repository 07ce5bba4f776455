"""Small Lennard-Jones test systems shared by the cpu backend tests (test_backends.py) and the
cuda backend tests (cuda_helpers.py): states from positions, LJ parameter sets, lattices, gases,
and one backend's forces, energy and virial on a copy of a state."""
import numpy as np

from mdgpu.pair.lj_cut import LJCut
from mdgpu.state import Box, State


def make_state(L, positions, types, ntypes, masses=None):
    st = State(box=Box(np.zeros(3), np.asarray(L, dtype=float)), ntypes=ntypes)
    for t in range(1, ntypes + 1):
        st.add_atoms(positions[types == t], t)
    st.mass[1:] = masses if masses is not None else 1.0 + 0.5 * np.arange(ntypes)
    st.mass_set[1:] = True
    return st


def lj_params(ntypes, rc=2.5, mix="geometric", shift=False, per_pair_cut=False):
    p = LJCut(ntypes, rc)
    p.mix, p.shift = mix, shift
    for t in range(1, ntypes + 1):
        p.set(t, t, 1.0 - 0.2 * (t - 1), 1.0 + 0.1 * (t - 1), rc - 0.3 * (t - 1) if per_pair_cut else None)
    if ntypes > 1:
        p.set(1, 2, 0.7, 1.02)
    return p


def fcc(ncell, a, jitter, rng):
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = np.array([[i, j, k] for k in range(ncell[2]) for j in range(ncell[1]) for i in range(ncell[0])])
    x = ((grid[:, None, :] + basis[None]) * a).reshape(-1, 3)
    return x + rng.normal(0, jitter, x.shape)


def random_gas(rng, n, L, rmin=0.85):
    """Random positions with no pair closer than rmin (minimum image)."""
    pts = []
    while len(pts) < n:
        p = rng.uniform(0, 1, 3) * L
        if pts:
            d = np.array(pts) - p
            d -= np.round(d / L) * L
            if (d * d).sum(axis=1).min() < rmin * rmin:
                continue
        pts.append(p)
    return np.array(pts)


def copy_state(st):
    new = State(box=st.box, ntypes=st.ntypes)
    for name in ("x", "v", "f", "types", "ids", "image", "mask"):
        if hasattr(st, name):
            setattr(new, name, getattr(st, name).copy())
    new.mass, new.mass_set = st.mass.copy(), st.mass_set.copy()
    return new


def evaluate(backend, st, params, skin=0.3):
    """Forces (id order), energy and virial of ``backend`` on a copy of ``st``."""
    st = copy_state(st)
    st.f = np.zeros_like(st.x)
    backend.attach(st, params.tables(), skin)
    backend.build_neighbors(st)
    res = backend.compute_forces(st, True, True)
    backend.sync_to_host(st)
    order = np.argsort(st.ids)
    return st.f[order], res.energy, res.virial
