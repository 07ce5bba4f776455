"""LAMMPS's thermo output: keywords evaluated on output steps, rows and the run's log block.

:class:`LammpsThermo` is the Simulation's reporter when a LAMMPS script drives it: it says
which quantities the printed keywords need (energy, virial), evaluates the keywords with
LAMMPS's normalisation (``thermo_modify norm``), prints header and rows in LAMMPS's layout
and the block LAMMPS prints around a run.
"""
from __future__ import annotations

import math
import time

from .. import thermo as th
from ..errors import MdgpuError
from ..reporting import Reporter
from ..state import cell_parameters
from . import log as lmplog

VIRIAL_KEYWORDS = ("press", "pxx", "pyy", "pzz", "pxy", "pxz", "pyz", "enthalpy")
CELL_KEYWORDS = ("cella", "cellb", "cellc", "cellalpha", "cellbeta", "cellgamma")
ENERGY_KEYWORDS = ("pe", "etotal", "evdwl", "epair", "enthalpy", "econserve")


class LammpsThermo(Reporter):
    """Thermo rows and run messages in LAMMPS's log format (settings: ``sim.thermo_settings``)."""

    def needs(self, sim):
        kw = sim.thermo_settings.keywords
        energy = any(k in ENERGY_KEYWORDS or k.startswith("v_") for k in kw)
        virial = any(k in VIRIAL_KEYWORDS or k.startswith("v_") for k in kw)
        return energy, virial

    def run_start(self, sim):
        out = sim.output
        out.print("Setting up Verlet run ...")
        out.print(f"  Unit style    : {sim.units.name}\n  Current step  : {sim.step}\n  Time step     : {sim.dt:g}")
        out.print(f"  mdgpu backend : {sim.backend.name} ({sim.backend.nthreads} threads), "
                  f"{sim.backend.precision} precision")

    def values(self, sim, result):
        ctx = ThermoContext(sim, result)
        sim._thermo_ctx = ctx  # v_ variables evaluated now see this step's keywords
        try:
            out = {k: ctx.value(k) for k in sim.thermo_settings.keywords}
        finally:
            sim._thermo_ctx = None
        for k in ("pe", "etotal", "epair", "press", "econserve"):
            if k in out and not math.isfinite(out[k]):
                raise MdgpuError(f"step {sim.step}: {k} is not finite ({out[k]}); the system blew up "
                                 "(timestep too large or atoms overlapping)")
        return out

    def lost_check(self, sim):
        """LAMMPS's check at every thermo row for atoms lost through non-periodic faces:
        ``thermo_modify lost error`` stops, ``warn`` warns once, ``ignore`` carries on."""
        seen = getattr(self, "_lost_seen", 0)
        lost = sim.lost_atoms[seen:]
        if not lost:
            return
        self._lost_seen = len(sim.lost_atoms)
        current = sim.state.natoms
        mode = sim.thermo_settings.lost
        counts = f"Lost atoms: original {current + len(lost)} current {current}"
        if mode == "error":
            step, aid, x = lost[0]
            raise MdgpuError(f"step {sim.step}: atom {aid} left the fixed box at step "
                             f"{step} (x = {' '.join(f'{c:.8g}' for c in x)}): {counts}")
        if mode == "warn" and not getattr(self, "_lost_warned", False):
            self._lost_warned = True
            self.warning(sim, counts)

    def row(self, sim, result, header=False):
        kw = sim.thermo_settings.keywords
        if header:
            # LAMMPS's line before each thermo header (log parsers key on it), with our memory
            mb = sim.backend.memory_bytes(sim.state) / 1048576.0
            sim.output.print(f"Per MPI rank memory allocation (min/avg/max) = {mb:.4g} | {mb:.4g} | {mb:.4g} Mbytes")
            sim.output.print(lmplog.thermo_header(kw))
        self.lost_check(sim)
        sim._last_result = result
        values = self.values(sim, result)
        sim.last = values
        sim._last_output = (sim.step, time.perf_counter())
        sim.output.print(lmplog.thermo_row(kw, [values[k] for k in kw]))
        for k in kw:
            sim._run_rows.setdefault(lmplog.header_name(k), []).append(values[k])

    def min_start(self, sim, mz):
        from .min_output import min_start  # the minimisation's set-up lines (lammps/min_output.py)
        min_start(sim, mz)

    def min_end(self, sim, mz):
        from .min_output import min_end
        min_end(sim, mz)

    def run_end(self, sim, info):
        summary = lmplog.run_summary(**info["summary"], units=sim.units)
        sim.output.print(summary if info["post"] else summary.splitlines()[0])
        stats = sim.stats
        sim.output.print(f"mdgpu computed forces on {stats.force_evals} steps, energy/virial on "
                         f"{stats.energy_evals} of them (thermo output steps only); finiteness of "
                         f"forces and positions checked on every step; no per-atom energy or virial")
        count, setup_s, loop_s = info.get("compile", (0, 0.0, 0.0))
        if count:
            sim.output.print(f"mdgpu: numba compiled or loaded {count} kernels, {setup_s:.3g} s at set-up and "
                             f"{loop_s:.3g} s during the loop (left out of Loop time and the sections)")
        sim.output.print("")


def thermo_keyword(sim, name, result=None):
    """Value of a thermo keyword now, normalised as thermo prints it (``norm``)."""
    return ThermoContext(sim, result if result is not None else sim._last_result).value(name)


class ThermoContext:
    """Thermo keywords of one output step, computed on demand and normalised as printed."""

    PRESSURE_INDEX = {"pxx": (0, 0, 0), "pyy": (1, 1, 1), "pzz": (2, 2, 2),
                      "pxy": (3, 0, 1), "pxz": (4, 0, 2), "pyz": (5, 1, 2)}

    def __init__(self, sim, result):
        self.sim = sim
        self.result = result
        self.cache = {}

    def _raw(self, k):
        sim, st = self.sim, self.sim.state
        n = st.natoms
        vol = st.box.volume
        if k == "step":
            return sim.step
        if k == "atoms":
            return n
        if k == "elapsed":
            return sim.step - sim._run_start
        if k == "time":
            return sim.time
        if k == "dt":
            return sim.dt
        if k == "cpu":
            return time.perf_counter() - sim._loop_t0 if sim._loop_t0 else 0.0
        if k in ("tpcpu", "spcpu"):
            step0, t_last = getattr(sim, "_last_output", (sim.step, time.perf_counter()))
            wall = time.perf_counter() - t_last
            if sim.step == step0 or wall <= 0.0:
                return 0.0
            return (sim.step - step0) * (sim.dt if k == "tpcpu" else 1.0) / wall
        if k == "temp":
            return th.temperature(st, sim.units, sim.temp_count) if n else 0.0
        # Extensive keywords are divided by the atom count as LAMMPS's thermo does it: each
        # energy on its own, sums of them from the divided parts (same rounding).
        if k == "ke":
            return self._norm(th.kinetic_energy(self.value("temp"), th.temperature_dof(st, sim.temp_count), sim.units))
        if k in ("pe", "epair", "evdwl"):  # LAMMPS adds the tail energy to all three
            e = self._energy()
            return self._norm(e + sim.tables.etail / vol)
        if k == "emol":
            return 0.0
        if k == "ecouple":
            return self._norm(sum(f.ecouple() for f in sim.fixes))
        if k == "etotal":
            return self.value("ke") + self.value("pe")
        if k == "econserve":
            return self.value("etotal") + self.value("ecouple")
        if k == "enthalpy":
            v = vol / n if self.norm else vol
            return self.value("etotal") + self.value("press") * v / sim.units.nktv2p
        if k == "vol":
            return vol
        if k == "density":
            return sim.units.mv2d * float(st.per_atom_mass().sum()) / vol
        if k in ("lx", "ly", "lz"):
            return float(st.box.lengths["xyz".index(k[1])])
        if k in ("xy", "xz", "yz"):
            return float(getattr(st.box, k))
        if k in CELL_KEYWORDS:
            return cell_parameters(st.box)[CELL_KEYWORDS.index(k)]
        if k in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi"):
            d = "xyz".index(k[0])
            return float(st.box.lo[d] if k[1:] == "lo" else st.box.hi[d])
        if k == "press":
            w = self._virial()
            dim = st.box.dimension
            return th.pressure(self.value("temp"), th.temperature_dof(st, sim.temp_count), float(w[:dim].sum()),
                               vol, sim.tables.ptail, sim.units, dim)
        if k in self.PRESSURE_INDEX:
            w = self._virial()
            idx = self.PRESSURE_INDEX[k]
            if st.box.dimension == 2 and 2 in idx[1:]:
                return 0.0  # LAMMPS reports no z components in 2-D
            m = st.per_atom_mass()
            kin = float((m * st.v[:, idx[1]] * st.v[:, idx[2]]).sum()) * sim.units.mvv2e
            inv_v = 1.0 / vol
            tail = sim.tables.ptail * inv_v if idx[0] < 3 else 0.0
            return (kin + (float(w[idx[0]]) + tail)) * inv_v * sim.units.nktv2p
        if k.startswith("v_"):
            if sim.variables is None:
                raise MdgpuError(f"thermo keyword {k}: no variables are defined")
            return sim.variables.evaluate_formula(k)
        raise MdgpuError(f"unknown thermo keyword {k}")

    def _energy(self):
        if self.result is None or self.result.energy is None:
            raise MdgpuError(f"energy was not computed on step {self.sim.step}")
        return self.result.energy

    def _virial(self):
        if self.result is None or self.result.virial is None:
            raise MdgpuError(f"the virial was not computed on step {self.sim.step}")
        return self.result.virial

    @property
    def norm(self):
        """thermo_modify norm, or LAMMPS's default: yes in lj units, no in the others."""
        ts, n = self.sim.thermo_settings, self.sim.state.natoms
        norm = ts.norm if ts.norm is not None else self.sim.units.name == "lj"
        return bool(norm) and n > 0

    def _norm(self, v):
        return v / self.sim.state.natoms if self.norm else v

    def value(self, k):
        if k not in self.cache:
            self.cache[k] = self._raw(k)
        return self.cache[k]
