"""fix langevin's tally and gjf primitives on host arrays (numpy), shared by the reference and
cpu backends (HostGroupOps delegates here; Backend.group_langevin_* documents them).

Per-atom state that outlives a step (gjf's lv and franprev) and the step's thermostat force
(flangevin) are per-id tables, float64, 3 id + d, so they follow atoms through sorts. The
random numbers are drawn in stream order (``slots``: atom id -> slot), uniforms as plain fix
langevin, RanMars gaussians with gjf (the generator's pending deviate at rng[101:103]).
Products and sums keep LAMMPS's association so the per-atom arithmetic is its bits.
"""
from __future__ import annotations

import numpy as np

from ..random_mars import STATE_SIZE, _fill_host, _gaussian_host

# tally scalars (``esc``): accumulated energy, the last step's sum, the energy a query at the
# run's first step resets to (LAMMPS's compute_scalar at beginstep) and the set-up's sum
ENERGY, ONESTEP, PENDING, ONESTEP0 = 0, 1, 2, 3


def _stream(state, slots):
    """(storage indices in stream order, their slots)."""
    k = slots.data[state.ids] if len(state.ids) else np.zeros(0, dtype=np.int32)
    member = np.flatnonzero(k >= 0)
    order = member[np.argsort(k[member], kind="stable")]
    return order, k[order]


def _per_id(values):
    return values.data.reshape(-1, 3)


def gjf_setup(state, bit, lv, dtf, gjfa, gjfsib, after):
    """LAMMPS's FixLangevin::setup with gjf around its post_force: before (``after`` False)
    v = (v - dtf/m f) / (gjfa gjfsib^2); after: v += dtf/m f and lv = v."""
    sel = np.flatnonzero(state.in_group(bit))
    dtfm = (dtf / state.mass[state.types[sel]])[:, None]
    if after:
        state.v[sel] += dtfm * state.f[sel]
        _per_id(lv)[state.ids[sel]] = state.v[sel]
    else:
        state.v[sel] -= dtfm * state.f[sel]
        state.v[sel] /= gjfa * gjfsib * gjfsib


def gjf_start(state, bit, lv, gjfa):
    """gjf's initial_integrate (before fix nve's): f /= gjfa, v = lv."""
    sel = np.flatnonzero(state.in_group(bit))
    state.f[sel] /= gjfa
    state.v[sel] = _per_id(lv)[state.ids[sel]]


def langevin_ext(state, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, gjf, tables, keep_flangevin,
                 bias=None):
    """fix langevin's post_force with tally and/or gjf: the forces of plain langevin (or of
    the GJF scheme, gjf = (gjfa, gjfsib)), flangevin kept when ``keep_flangevin``. ``bias``
    (host N x 3, plain scheme only): the drag acts on u = v - bias, a component with u == 0
    gets no random force, v is rewritten as u + bias, and flangevin is that drag plus that
    kick (LAMMPS's BIAS with TALLY; its tally later dots flangevin with the whole v)."""
    order, k = _stream(state, slots)
    rnd = np.empty(3 * nslots)
    if gjf is None:
        _fill_host(rng.data, rnd, 3 * nslots)
    else:
        _gaussian_host(rng.data, STATE_SIZE, rnd, 3 * nslots)
    lv, franprev, flang = (_per_id(t) for t in tables)
    types = state.types[order]
    gamma1 = gfactor1.data[types][:, None]
    gamma2 = (gfactor2.data[types] * tsqrt)[:, None]
    u = rnd.reshape(-1, 3)[k]
    v = state.v[order]
    ids = state.ids[order]
    if bias is None:
        fdrag = gamma1 * v
    else:
        b = bias[order]
        v = v - b
        fdrag = gamma1 * v
        state.v[order] = v + b
    if gjf is None:
        fran = gamma2 * (u - 0.5)
        if bias is not None:
            fran[v == 0.0] = 0.0
        state.f[order] += fdrag + fran
        fl = fdrag + fran
    else:
        gjfa, gjfsib = gjf
        fnew = gamma2 * u
        lvi = gjfsib * v
        lv[ids] = lvi
        fran = 0.5 * (fnew + franprev[ids]) * gjfa
        franprev[ids] = fnew
        state.f[order] = state.f[order] * gjfa + (fdrag * gjfa + fran)
        fl = gamma1 * lvi / gjfsib / gjfsib + (2 * fran / gjfa - fnew) / gjfsib
    if zero and len(order):
        mean = fran.sum(axis=0) / len(order)
        state.f[order] -= mean
        fl = fl - mean
    if keep_flangevin:
        flang[ids] = fl


def langevin_end(state, bit, tables, esc, tally, gjf, vfull, dt, dtf, t_period, mode):
    """fix langevin's end_of_step (mode "step", "reset": the first step after a query at
    the run's first step) or its tally at set-up (mode "setup": no velocity change)."""
    sel = np.flatnonzero(state.in_group(bit))
    ids = state.ids[sel]
    lv, franprev, flang = (_per_id(t) for t in tables)
    s = esc.data
    if tally:
        vel = lv[ids] if gjf is not None else state.v[sel]
        fl = flang[ids]
        onestep = float(((fl[:, 0] * vel[:, 0] + fl[:, 1] * vel[:, 1]) + fl[:, 2] * vel[:, 2]).sum())
        if mode == "setup":
            s[ONESTEP0] = onestep
            s[PENDING] = (-0.5 if gjf is not None else 0.5) * onestep * dt
        else:
            s[ONESTEP] = onestep
            s[ENERGY] = (s[PENDING] if mode == "reset" else s[ENERGY]) + onestep * dt
    if gjf is None or mode == "setup":
        return
    gjfa, gjfsib = gjf
    v = state.v[sel]
    old = lv[ids]
    if vfull:
        dtfm = (dtf / state.mass[state.types[sel]])[:, None]
        new = (0.5 * gjfsib * gjfsib * (v + dtfm * state.f[sel] / gjfa)
               + dtfm * 0.5 * (gjfsib * flang[ids] - franprev[ids])
               + (gjfsib * gjfa * 0.5 + dt * 0.25 / t_period / gjfsib) * old)
    else:
        new = old
    lv[ids] = v
    state.v[sel] = new
