"""The device control block: a small int32 array that lets the neighbour decision stay on the
device. Kernels of the rebuild sequence receive ``(ctl, gate)`` and return at once when
``ctl[gate] == 0``, so the host can enqueue a conditional rebuild every step without reading
anything back. Slots:
"""
import numpy as np
from numba import cuda

GATE_BUILD = 0      # 1: this step rebuilds (written by ``decide``)
GATE_REORDER = 1    # 1: this build also reorders atoms into cell order
AGO = 2             # steps since the last build (LAMMPS's "ago")
BUILDS = 3          # builds since attach
DANGEROUS = 4       # builds triggered on the first step the check was allowed
MOVED = 5           # 1: some atom moved more than skin/2 since the last build
NEED = 6            # largest neighbour count seen by a build (overflow when > stride)
ALWAYS = 7          # constant 1: the gate of ungated calls
FORCE_BUILD = 8     # host request: rebuild at the next decision (after growing the list)
NONFINITE = 9       # sticky 1: some force evaluation met a non-finite position or force
LOST = 10           # atoms beyond a fixed (f) face, counted on request (box_extent)
REGRID = 11         # sticky 1: a build found the box too small for the grid's image codes (box_change)
GRID_CHANGES = 12   # builds whose device grid differed from the one before, a counter (regrid)
CLAMPED = 13        # sticky 1: a build wanted more cells than the arrays hold (regrid)
# NCTL - 1 stays 0: the backend's NEVER gate
NCTL = 16


def new_control() -> np.ndarray:
    ctl = np.zeros(NCTL, dtype=np.int32)
    ctl[ALWAYS] = 1
    return ctl


def decide(ctl, every, delay, check, reorder_every):
    """One thread: LAMMPS's every/delay/check rule, as the Simulation applies it on the host."""
    if cuda.grid(1) != 0:
        return
    ago = ctl[AGO] + 1
    build = 0
    if ctl[FORCE_BUILD] != 0:
        build = 1
        ctl[FORCE_BUILD] = 0
    elif ago >= delay and ago % every == 0:
        if check == 0:
            build = 1
        elif ctl[MOVED] != 0:
            build = 1
            if ago == max(every, delay):
                ctl[DANGEROUS] += 1
    ctl[MOVED] = 0
    if build != 0:
        ctl[AGO] = 0
        ctl[BUILDS] += 1
        ctl[GATE_REORDER] = 1 if (reorder_every > 0 and ctl[BUILDS] % reorder_every == 0) else 0
    else:
        ctl[AGO] = ago
        ctl[GATE_REORDER] = 0
    ctl[GATE_BUILD] = build


def request_build(ctl, reorder):
    """One thread: open the build gate for a host-driven build (``build_neighbors``)."""
    if cuda.grid(1) != 0:
        return
    ctl[GATE_BUILD] = 1
    ctl[GATE_REORDER] = reorder
    ctl[AGO] = 0
    ctl[BUILDS] += 1
    ctl[MOVED] = 0


def open_build(ctl, reorder, dangerous):
    """One thread: open the build gate for a build the host scheduled (``neighbor_step``):
    the host knows every/delay (and, with check yes, has read MOVED), so non-build steps
    launch nothing; ``dangerous`` 1 counts LAMMPS's dangerous build."""
    if cuda.grid(1) != 0:
        return
    ctl[GATE_BUILD] = 1
    ctl[GATE_REORDER] = reorder
    ctl[AGO] = 0
    ctl[BUILDS] += 1
    ctl[DANGEROUS] += dangerous
    ctl[MOVED] = 0
    ctl[FORCE_BUILD] = 0
