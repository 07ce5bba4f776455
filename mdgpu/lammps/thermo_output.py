"""LAMMPS's thermo output: keywords evaluated on output steps, rows and the run's log block.

:class:`LammpsThermo` is the Simulation's reporter when a LAMMPS script drives it: it says
which quantities the printed keywords need (energy, virial), evaluates the keywords with
LAMMPS's normalisation (``thermo_modify norm``), prints header and rows in LAMMPS's layout
and the block LAMMPS prints around a run.
"""
from __future__ import annotations

import math
import time

import re

from ..compute.base import NOTHING, Demand
from ..errors import MdgpuError, NotSupportedError
from ..reporting import Reporter
from ..state import cell_parameters
from . import log as lmplog
from .thermo_format import ThermoLayout

VIRIAL_KEYWORDS = ("press", "pxx", "pyy", "pzz", "pxy", "pxz", "pyz", "enthalpy")
CELL_KEYWORDS = ("cella", "cellb", "cellc", "cellalpha", "cellbeta", "cellgamma")
ENERGY_KEYWORDS = ("pe", "etotal", "evdwl", "epair", "enthalpy", "econserve")
ZERO_KEYWORDS = ("emol", "ebond", "eangle", "edihed", "eimp", "ecoul", "elong")
TEMP_KEYWORDS = ("temp", "ke", "etotal", "econserve", "enthalpy")
PE_KEYWORDS = ("pe", "etotal", "econserve", "enthalpy")
# Keywords a row evaluates from the step's ForceResult, the thermo computes (reduced on the
# backend: see reads_host_state), the fixes' scalar arrays and the host box: with only these
# (and c_/f_ of computes and fixes with reads_host_state False) a device backend copies no
# per-atom state at a thermo step.
DEVICE_KEYWORDS = frozenset(("step", "elapsed", "elaplong", "dt", "time", "cpu", "tpcpu", "spcpu", "atoms",
                             "temp", "ke", "pe", "press", "pxx", "pyy", "pzz", "pxy", "pxz", "pyz", "etotal",
                             "evdwl", "epair", "ecouple", "econserve", "etail", "enthalpy", "vol", "density",
                             "lx", "ly", "lz", "xy", "xz", "yz", "xlo", "xhi", "ylo", "yhi", "zlo", "zhi",
                             "xlat", "ylat", "zlat", *CELL_KEYWORDS, *ZERO_KEYWORDS))
# c_ID, c_ID[I], c_ID[I][J] (f_ likewise): LAMMPS's thermo references to computes and fixes
REFERENCE = re.compile(r"^([cf])_([A-Za-z0-9_]+)(?:\[(\d+)\])?(?:\[(\d+)\])?$")
# Fix styles whose LAMMPS version has global output mdgpu's does not model (f_ID refused as
# not supported rather than with LAMMPS's "does not compute" message).
FIX_OUTPUT_NOT_MODELLED = {"nvt": "vector", "addforce": "scalar", "wall/reflect": "",
                           "momentum": ""}


def parse_reference(keyword):
    """(kind "c"|"f", ID, index or 0, second index or 0) of a c_/f_ keyword, None otherwise."""
    m = REFERENCE.match(keyword)
    if m is None:
        return None
    return m.group(1), m.group(2), int(m.group(3) or 0), int(m.group(4) or 0)


def fix_vector_value(fix, sim, i):
    """Entry i (1-based) of a fix's global vector: fixes give it as compute_vector(index
    from 0, sim) (one entry) or as compute_vector(sim) (the whole vector)."""
    import inspect
    params = list(inspect.signature(fix.compute_vector).parameters)
    if params and params[0] == "i":
        return float(fix.compute_vector(i - 1, sim))
    return float(fix.compute_vector(sim)[i - 1])


def _find_fix(sim, fid):
    for f in sim.fixes:
        if f.id == fid:
            return f
    return None


def check_reference(sim, keyword):
    """LAMMPS's checks of a c_/f_ thermo keyword at run set-up (Thermo::init); returns the
    compute or fix it names."""
    kind, rid, i, j = parse_reference(keyword)
    if kind == "c":
        comp = sim.computes.get(rid)
        if comp is None:
            raise MdgpuError(f"Could not find thermo custom compute ID: {rid}")
        if j:
            raise MdgpuError(f"Thermo custom compute {rid} does not compute an array")
        if i == 0 and not comp.scalar_flag:
            raise MdgpuError(f"Thermo custom compute {rid} does not compute a scalar")
        if i and not comp.vector_flag:
            raise MdgpuError(f"Thermo custom compute {rid} does not compute a vector")
        if i and i > comp.size_vector:
            raise MdgpuError(f"Thermo custom compute {rid} vector is accessed out-of-range")
        return comp
    fix = _find_fix(sim, rid)
    if fix is None:
        raise MdgpuError(f"Could not find thermo custom fix ID: {rid}")
    want = "array" if j else "vector" if i else "scalar"
    has = getattr(fix, f"compute_{want}", None) is not None
    if not has and want in FIX_OUTPUT_NOT_MODELLED.get(fix.style, "").split():
        raise NotSupportedError(f"the global {want} of fix {fix.style} (thermo keyword {keyword}) is not "
                                "supported by mdgpu")
    if not has:
        raise MdgpuError(f"Thermo custom fix {rid} does not compute a{'n' if want == 'array' else ''} {want}")
    if i and i > getattr(fix, "size_vector", 0):
        raise MdgpuError(f"Thermo custom fix {rid} vector is accessed out-of-range")
    return fix


def thermo_compute(sim, role):
    """The compute thermo uses for ``role`` ("temp", "press", "pe"): thermo_temp,
    thermo_press, thermo_pe unless thermo_modify named others."""
    from .commands.computes import thermo_computes
    cid = getattr(sim.reporter, f"{role}_id", f"thermo_{role}")
    comp = thermo_computes(sim).get(cid)
    if comp is None:
        raise MdgpuError(f"Could not find thermo compute with ID {cid}")
    return comp


class LammpsThermo(Reporter):
    """Thermo rows and run messages in LAMMPS's log format (settings: ``sim.thermo_settings``)."""

    temp_id, press_id, pe_id = "thermo_temp", "thermo_press", "thermo_pe"
    # LAMMPS's Error counters (thermo_modify warn): warnings issued, the limit (100; < 0 none
    # printed, 0 all), the count seen at the last thermo row, "Too many warnings" printed.
    numwarn, maxwarn, allwarn, warnbefore = 0, 100, 0, False
    layout = None

    def warning(self, sim, text):
        self.numwarn += 1
        if self.maxwarn != 0 and (self.numwarn > self.maxwarn or self.allwarn > self.maxwarn or self.maxwarn < 0):
            return
        sim.output.print(f"WARNING: {text}")

    def warn_check(self, sim):
        """At each thermo row, as LAMMPS's: say once that warnings beyond the limit are dropped."""
        if self.maxwarn > 0 and not self.warnbefore and self.numwarn > self.maxwarn:
            self.warnbefore = True
            sim.output.print(f"WARNING: Too many warnings: {self.numwarn} vs {self.maxwarn}. "
                             "All future warnings will be suppressed")
        self.allwarn = self.numwarn

    def keywords(self, sim):
        """The printed keywords: the layout's (with LAMMPS's added Volume) once a run set it up."""
        return self.layout.keywords if self.layout is not None else sim.thermo_settings.keywords

    def new_layout(self, sim):
        box = sim.state.box
        self.layout = ThermoLayout(sim.thermo_settings, bool(box.changing or box.shrink_wrapped))
        return self.layout

    def needs(self, sim):
        """The Demand of the printed keywords: energy and virial for the built-in keywords
        that read them, every v_ (a variable may read anything), and the demand of each
        compute a keyword invokes (thermo_pe: energy; thermo_press: virial; c_ID: its own)."""
        kw = self.keywords(sim)
        energy = any(k in ENERGY_KEYWORDS or k.startswith("v_") for k in kw)
        virial = any(k in VIRIAL_KEYWORDS or k.startswith("v_") for k in kw)
        d = Demand(energy, virial)
        for k in kw:
            ref = parse_reference(k)
            if ref is not None and ref[0] == "c" and ref[1] in sim.computes:
                d = d | _compute_demand(sim, sim.computes[ref[1]])
        return d

    def reads_host_state(self, sim):
        """True unless every printed keyword is a DEVICE_KEYWORDS one whose thermo compute
        (temp, press, pe) reduces on the backend, or a c_/f_ reference to a compute or fix
        that declares ``reads_host_state = False`` (fix/_values.py's rule for fix ave/*)."""
        kw = self.keywords(sim)
        for k in kw:
            if k in DEVICE_KEYWORDS:
                continue
            ref = parse_reference(k)
            if ref is None:
                return True  # v_ and anything else: may read per-atom state
            obj = sim.computes.get(ref[1]) if ref[0] == "c" else _find_fix(sim, ref[1])
            if obj is None or getattr(obj, "reads_host_state", True):
                return True
        from .commands.computes import thermo_computes
        roles = {"temp": TEMP_KEYWORDS + ("press",) + tuple(ThermoContext.PRESSURE_INDEX),
                 "press": VIRIAL_KEYWORDS, "pe": PE_KEYWORDS}
        for role, keys in roles.items():
            if any(k in keys for k in kw):
                comp = thermo_computes(sim).get(getattr(self, f"{role}_id", f"thermo_{role}"))
                if comp is None or getattr(comp, "reads_host_state", True):
                    return True
        return False

    def run_start(self, sim):
        from .commands.computes import thermo_computes
        # The last run's layout goes: until this run's header makes the new one, ``needs``
        # and ``reads_host_state`` read the current thermo_style (a set-up that asked for
        # the old keywords' energies would take the energy kernel, whose force bits differ
        # from the forces-only kernel's, and the run would depend on what ran before it).
        self.layout = None
        thermo_computes(sim)
        sim._computes_live = True
        for k in sim.thermo_settings.keywords:
            if parse_reference(k) is not None:
                check_reference(sim, k)
        for role in ("temp", "press", "pe"):
            if any(k in keys for k in sim.thermo_settings.keywords
                   for keys in [{"temp": TEMP_KEYWORDS, "press": VIRIAL_KEYWORDS, "pe": PE_KEYWORDS}[role]]):
                thermo_compute(sim, role)
        out = sim.output
        out.print("Setting up Verlet run ...")
        out.print(f"  Unit style    : {sim.units.name}\n  Current step  : {sim.step}\n  Time step     : {sim.dt:g}")
        out.print(f"  mdgpu backend : {sim.backend.name} ({sim.backend.nthreads} threads), "
                  f"{sim.backend.precision} precision")

    def values(self, sim, result):
        ctx = ThermoContext(sim, result)
        sim._thermo_ctx = ctx  # v_ variables evaluated now see this step's keywords
        try:
            out = {k: ctx.value(k) for k in self.keywords(sim)}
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
        self.warn_check(sim)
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
        layout = self.layout if self.layout is not None and not header else self.new_layout(sim)
        kw = layout.keywords
        if header:
            # LAMMPS's line before each thermo header (log parsers key on it), with our memory
            mb = sim.backend.memory_bytes(sim.state) / 1048576.0
            sim.output.print(f"Per MPI rank memory allocation (min/avg/max) = {mb:.4g} | {mb:.4g} | {mb:.4g} Mbytes")
            text = layout.header()
            if text is not None:
                sim.output.print(text)
        self.lost_check(sim)
        sim._last_result = result
        values = self.values(sim, result)
        sim.last = values
        sim._last_output = (sim.step, time.perf_counter())
        # multi's CPU: 0 on a run's first row, as LAMMPS's (its timer starts after set-up)
        cpu = 0.0 if sim.step == sim._run_start or not sim._loop_t0 else time.perf_counter() - sim._loop_t0
        sim.output.print(layout.row([values[k] for k in kw], sim.step, cpu))
        # sim.thermo's columns carry the printed names (thermo_modify colname), as log parsers read them
        for name, k in zip(layout.names, kw):
            sim._run_rows.setdefault(name, []).append(values[k])

    def footer(self, sim):
        text = self.layout.footer() if self.layout is not None else None
        if text is not None:
            sim.output.print(text)

    def min_start(self, sim, mz):
        from .commands.computes import thermo_computes
        from .min_output import min_start  # the minimisation's set-up lines (lammps/min_output.py)
        self.layout = None  # as at a run's start: the current thermo_style decides the set-up's demand
        thermo_computes(sim)  # made before the set-up's init: rows reduce on the backend, as in a run
        sim._computes_live = True
        min_start(sim, mz)

    def min_end(self, sim, mz):
        from .min_output import min_end
        sim._computes_live = False
        self.footer(sim)
        min_end(sim, mz)

    def run_end(self, sim, info):
        sim._computes_live = False  # between runs computes read the (synced) host state
        self.footer(sim)
        summary = lmplog.run_summary(**info["summary"], units=sim.units)
        sim.output.print(summary if info["post"] else summary.splitlines()[0])
        stats = sim.stats
        peratom = (f"per-atom energy/virial on {stats.peratom_evals}" if stats.peratom_evals
                   else "no per-atom energy or virial")
        sim.output.print(f"mdgpu computed forces on {stats.force_evals} steps, energy/virial on "
                         f"{stats.tally_evals} of them (the steps that print or use them), {peratom}; "
                         f"finiteness of forces and positions checked on every step")
        count, setup_s, loop_s = info.get("compile", (0, 0.0, 0.0))
        if count:
            sim.output.print(f"mdgpu: numba compiled or loaded {count} kernels, {setup_s:.3g} s at set-up and "
                             f"{loop_s:.3g} s during the loop (left out of Loop time and the sections)")
        sim.output.print("")


def thermo_keyword(sim, name, result=None):
    """Value of a thermo keyword now, normalised as thermo prints it (``norm``)."""
    return ThermoContext(sim, result if result is not None else sim._last_result).value(name)


def _compute_demand(sim, comp):
    d = comp.demand
    temp_id = getattr(comp, "id_temp", None)
    if temp_id is not None and temp_id in sim.computes and sim.computes[temp_id] is not comp:
        d = d | sim.computes[temp_id].demand
    return d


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
            return thermo_compute(sim, "temp").scalar(sim) if n else 0.0
        # Extensive keywords are divided by the atom count as LAMMPS's thermo does it: each
        # energy on its own, sums of them from the divided parts (same rounding).
        if k == "ke":
            temp = thermo_compute(sim, "temp")
            return self._norm(self.value("temp") * (0.5 * temp.dof * sim.units.boltz))
        if k == "pe":
            return self._norm(thermo_compute(sim, "pe").scalar(sim))
        if k in ("epair", "evdwl"):  # LAMMPS adds the tail energy to both
            e = self._energy()
            return self._norm(e + sim.tables.etail / vol)
        if k in ZERO_KEYWORDS:
            return 0.0
        if k == "etail":
            return self._norm(sim.tables.etail / vol)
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
        if k in ("xlat", "ylat", "zlat"):  # the current lattice's spacings (LAMMPS's default: 1)
            lattice = getattr(sim, "lattice", None)
            return float(lattice.spacing["xyz".index(k[0])]) if lattice is not None else 1.0
        if k in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi"):
            d = "xyz".index(k[0])
            return float(st.box.lo[d] if k[1:] == "lo" else st.box.hi[d])
        if k == "press":
            return thermo_compute(sim, "press").scalar(sim)
        if k in self.PRESSURE_INDEX:
            return float(thermo_compute(sim, "press").vector(sim)[self.PRESSURE_INDEX[k][0]])
        if k.startswith(("c_", "f_")):
            return self._reference(k)
        if k.startswith("v_"):
            if sim.variables is None:
                raise MdgpuError(f"thermo keyword {k}: no variables are defined")
            if getattr(sim.variables, "is_atom_style", lambda n: False)(k[2:].split("[")[0]):
                raise MdgpuError(f"Thermo custom variable {k[2:]} is not an equal-style variable")
            return sim.variables.evaluate_formula(k)
        raise MdgpuError(f"unknown thermo keyword {k}")

    def _reference(self, k):
        """c_ID, c_ID[I], f_ID, f_ID[I] with LAMMPS's normalisation: extensive values are
        divided by the atom count when norm is yes."""
        sim = self.sim
        ref = parse_reference(k)
        if ref is None:
            raise MdgpuError(f"unknown thermo keyword {k}")
        kind, _, i, _ = ref
        obj = check_reference(sim, k)
        if kind == "c":
            if i == 0:
                return self._norm(obj.scalar(sim)) if obj.extscalar else obj.scalar(sim)
            value = float(obj.vector(sim)[i - 1])
            ext = obj.extvector
        else:
            if i == 0:
                value = float(obj.compute_scalar(sim))
                return self._norm(value) if getattr(obj, "extscalar", False) else value
            value = fix_vector_value(obj, sim, i)
            ext = getattr(obj, "extvector", False)
        if ext is True or ext == 1:
            return self._norm(value)
        if ext not in (False, 0):  # a per-entry list (LAMMPS's extlist)
            return self._norm(value) if ext[i - 1] else value
        return value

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
