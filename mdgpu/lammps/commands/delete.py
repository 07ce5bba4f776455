"""``delete_atoms group|region|overlap`` with LAMMPS's choice of atoms and its atom IDs.

LAMMPS removes an atom by moving its last stored atom into the hole, and ``compress yes``
(the default for atomic systems) renumbers IDs 1..N in that storage order; ``overlap``
visits atoms in storage order and deletes atom I of a close pair only if its partner J was
not deleted before (J stored here) or, for J a periodic image, by the IDs' order. All of this
follows LAMMPS's storage order (Simulation.stream_order, LammpsStorageOrder), which is kept up to date here.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ...errors import MdgpuError, NotSupportedError
from .common import _finite, _yesno


@njit(cache=True)
def _overlap_flags(x, tag, mask, L, periodic, cut, g1, g2, dlist):
    """LAMMPS's delete_atoms overlap on one process. x, tag, mask in LAMMPS storage order,
    x wrapped into the box; images (ghosts) are x + s L for s in -1, 0, 1 per periodic
    dimension, as LAMMPS's ghost atoms. dlist (int8) is filled in place."""
    n = x.shape[0]
    cutsq = cut * cut
    both = g1 | g2
    for i in range(n):
        # atoms outside group 1 are never deleted; LAMMPS skips all their pairs
        if not (mask[i] & g1):
            continue
        deleted = False
        for j in range(n):
            if deleted:
                break
            if not (mask[j] & both) or not (mask[j] & g2):
                continue
            for sx in range(-1, 2):
                if deleted:
                    break
                if sx != 0 and not periodic[0]:
                    continue
                dx = x[i, 0] - (x[j, 0] + sx * L[0]) if sx != 0 else x[i, 0] - x[j, 0]
                if abs(dx) >= cut:
                    continue
                for sy in range(-1, 2):
                    if deleted:
                        break
                    if sy != 0 and not periodic[1]:
                        continue
                    dy = x[i, 1] - (x[j, 1] + sy * L[1]) if sy != 0 else x[i, 1] - x[j, 1]
                    if abs(dy) >= cut:
                        continue
                    for sz in range(-1, 2):
                        if sz != 0 and not periodic[2]:
                            continue
                        ghost = sx != 0 or sy != 0 or sz != 0
                        if j == i and not ghost:
                            continue
                        dz = x[i, 2] - (x[j, 2] + sz * L[2]) if sz != 0 else x[i, 2] - x[j, 2]
                        rsq = dx * dx + dy * dy + dz * dz
                        if rsq >= cutsq:
                            continue
                        if not ghost:
                            if dlist[j]:
                                continue
                        elif (mask[i] & g2) and (mask[j] & g1) and tag[i] > tag[j]:
                            continue
                        dlist[i] = 1
                        deleted = True
                        break


def _compact(order_ids: np.ndarray, dlist: np.ndarray) -> np.ndarray:
    """LAMMPS's removal loop: a deleted atom's slot takes the last stored atom."""
    ids = list(order_ids.tolist())
    flags = list(dlist.tolist())
    i, n = 0, len(ids)
    while i < n:
        if flags[i]:
            ids[i] = ids[n - 1]
            flags[i] = flags[n - 1]
            n -= 1
        else:
            i += 1
    return np.array(ids[:n], dtype=np.int64)


class DeleteCommands:
    def cmd_delete_atoms(self, args):
        st = self.sim.state
        if st is None:
            raise MdgpuError("delete_atoms command before the simulation box is defined")
        if not args:
            raise MdgpuError("missing arguments (usage: delete_atoms group|region|overlap ...)")
        style = args[0]
        need = {"group": 2, "region": 2, "overlap": 4}.get(style)
        if style in ("random", "variable"):
            raise NotSupportedError(f"delete_atoms style {style} is not supported by mdgpu")
        if style == "porosity":
            raise MdgpuError("the delete_atoms porosity keyword has been removed from LAMMPS "
                             "(use delete_atoms random)")
        if need is None:
            raise MdgpuError(f"unknown delete_atoms style {style}")
        if len(args) < need:
            raise MdgpuError(f"missing arguments for delete_atoms {style}")
        self.sim.backend.sync_to_host(st)
        order = self.sim.stream_order()  # storage indices in LAMMPS's order
        if style == "group":
            bit = self._group(args[1])
            compress = self._delete_options(args[2:])
            dlist = st.in_group(bit)[order].astype(np.int8)
        elif style == "region":
            if args[1] not in self.regions:
                raise MdgpuError(f"could not find delete_atoms region ID {args[1]}")
            region = self.regions[args[1]]
            compress = self._delete_options(args[2:])
            dlist = region.contains(st.x)[order].astype(np.int8)
        else:
            dlist = self._overlap(args, st, order)
            compress = self._delete_options(args[4:])
        before = st.natoms
        new_order = _compact(st.ids[order], dlist)
        keep = np.isin(st.ids, new_order)
        st.permute(np.flatnonzero(keep))  # mdgpu's own storage order is kept
        if compress:
            newid = np.zeros(int(new_order.max()) + 1 if len(new_order) else 1, dtype=np.int64)
            newid[new_order] = np.arange(1, len(new_order) + 1)
            st.ids = newid[st.ids]
            new_order = newid[new_order]
        self.sim.order_tracker.ids = new_order  # LammpsStorageOrder (mdgpu/lammps/storage_order.py)
        self.out.print(f"Deleted {before - st.natoms} atoms, new total = {st.natoms}")

    def _overlap(self, args, st, order):
        cut = _finite(args[1], "delete_atoms overlap cutoff")
        g1, g2 = self._group(args[2]), self._group(args[3])
        self._delete_options(args[4:])
        self.out.print("System init for delete_atoms ...")
        if self.sim.pair is None:
            raise MdgpuError("delete_atoms overlap requires a pair style be defined")
        if self.sim.neighbor.exclude:  # LAMMPS's overlap list leaves the excluded pairs out too
            raise NotSupportedError("delete_atoms overlap with neigh_modify exclude is not supported by mdgpu")
        counts = np.bincount(st.types, minlength=st.ntypes + 1)
        tables = self.sim.pair.tables(counts)
        skin = self.sim.neighbor.skin
        cutneigh = tables.cut[1:, 1:] + skin
        if cut > float(cutneigh.max()):
            raise MdgpuError(f"delete_atoms cutoff {cut:g} is larger than the neighbor cutoff {float(cutneigh.max()):g}")
        if cut > float(cutneigh.min()):
            self.out.print("WARNING: Delete_atoms cutoff > minimum neighbor cutoff")
        if st.box.triclinic:
            raise NotSupportedError("delete_atoms overlap in a triclinic box is not supported by mdgpu")
        st.wrap()  # LAMMPS applies periodic boundaries before it builds its lists
        dlist = np.zeros(st.natoms, dtype=np.int8)
        if st.natoms:
            _overlap_flags(np.ascontiguousarray(st.x[order]), st.ids[order].copy(), st.mask[order].copy(),
                           st.box.lengths.astype(np.float64), np.array(st.box.periodic, dtype=np.bool_),
                           float(cut), int(g1), int(g2), dlist)
        return dlist

    def _delete_options(self, args):
        compress = True
        k = 0
        while k < len(args):
            key = args[k]
            if key in ("compress", "bond", "mol") and k + 1 >= len(args):
                raise MdgpuError(f"missing value for delete_atoms keyword {key}")
            if key == "compress":
                compress = _yesno(args[k + 1], "compress")
            elif key in ("bond", "mol"):
                raise NotSupportedError(f"delete_atoms keyword {key} is not supported by mdgpu "
                                        "(atom_style atomic has no bonds or molecules)")
            else:
                raise MdgpuError(f"unknown delete_atoms option {key}")
            k += 2
        return compress
