"""A thermostat's temperature compute (``fix_modify ID temp CID``), as LAMMPS's FixNH,
FixTempRescale and FixLangevin use it: the compute's T and dof replace the fix's own group
temperature, and a compute with a velocity bias (temp/partial, temp/com, temp/region) has
it removed before the velocities are scaled and restored after.

On the backend the fix reserves ``SCRATCH`` slots at the end of its scalar array; the
compute leaves its temperature there and ``copy_slot`` moves it to where the fix's scalar
program reads it, so on cuda the exchange stays on the device.
"""
from __future__ import annotations

import numpy as np

from ..compute.temp import SCRATCH, copy_slot
from ..errors import MdgpuError


def modify_temp(fix, sim, cid, missing, notemp, warning, warn_when):
    """Point ``fix`` at compute ``cid`` (checked now, as LAMMPS's modify_param); ``missing``,
    ``notemp``: the fix's LAMMPS messages (with {id}); ``warn_when(compute)``: the warning."""
    comp = getattr(sim, "computes", {}).get(cid)
    if comp is None:
        raise MdgpuError(missing.format(id=cid))
    if not comp.tempflag:
        raise MdgpuError(notemp.format(id=cid))
    if warn_when(comp):
        sim.reporter.warning(sim, warning)
    fix.id_temp = cid


def temperature(fix, sim):
    """The fix's temperature compute at set-up, or None for its own group temperature."""
    cid = getattr(fix, "id_temp", None)
    if cid is None:
        return None
    comp = sim.computes.get(cid)
    if comp is None:
        raise MdgpuError(f"Temperature ID {cid} for fix {fix.id} does not exist")
    return comp


def with_scratch(values, core, comp):
    """The fix's scalars: the first ``core`` of ``values`` kept, SCRATCH more when a
    compute is used (its base slot is ``core``)."""
    s = np.zeros(core + (SCRATCH if comp is not None else 0))
    v = np.asarray(values, dtype=np.float64)[:core]
    s[:len(v)] = v
    return s


def reduce_temperature(comp, sim, sc, base, slot):
    """sc[slot] = the compute's temperature (reduced at sc[base...] on the backend)."""
    comp.temperature_into(sim, sc, base)
    sim.backend.scalar_program(copy_slot, sc, base, slot)
