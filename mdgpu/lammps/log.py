"""Screen/log text in LAMMPS's layout, so tools that parse LAMMPS logs read ours.

Only the layout is LAMMPS's; the wording of mdgpu-specific lines is our own.
"""
from __future__ import annotations

import sys
import time

# thermo keyword -> (column header, is integer)
THERMO_KEYWORDS = {
    "step": ("Step", True), "elapsed": ("Elapsed", True), "atoms": ("Atoms", True),
    "time": ("Time", False), "dt": ("Dt", False), "cpu": ("CPU", False),
    "temp": ("Temp", False), "press": ("Press", False), "pe": ("PotEng", False),
    "ke": ("KinEng", False), "etotal": ("TotEng", False), "evdwl": ("E_vdwl", False),
    "epair": ("E_pair", False), "emol": ("E_mol", False), "vol": ("Volume", False),
    "density": ("Density", False), "lx": ("Lx", False), "ly": ("Ly", False), "lz": ("Lz", False),
    "xlo": ("Xlo", False), "xhi": ("Xhi", False), "ylo": ("Ylo", False), "yhi": ("Yhi", False),
    "zlo": ("Zlo", False), "zhi": ("Zhi", False),
    "xy": ("Xy", False), "xz": ("Xz", False), "yz": ("Yz", False), "cella": ("Cella", False),
    "cellb": ("Cellb", False), "cellc": ("Cellc", False), "cellalpha": ("CellAlpha", False),
    "cellbeta": ("CellBeta", False), "cellgamma": ("CellGamma", False),
    "xlat": ("Xlat", False), "ylat": ("Ylat", False), "zlat": ("Zlat", False),
    "pxx": ("Pxx", False), "pyy": ("Pyy", False), "pzz": ("Pzz", False),
    "pxy": ("Pxy", False), "pxz": ("Pxz", False), "pyz": ("Pyz", False),
    "tpcpu": ("T/CPU", False), "spcpu": ("S/CPU", False), "enthalpy": ("Enthalpy", False),
    "ecouple": ("Ecouple", False), "econserve": ("Econserve", False),
    # no bonds, charges or kspace in mdgpu: these print LAMMPS's zeros (multi and yaml list them)
    "ebond": ("E_bond", False), "eangle": ("E_angle", False), "edihed": ("E_dihed", False),
    "eimp": ("E_impro", False), "ecoul": ("E_coul", False), "elong": ("E_long", False),
    "etail": ("E_tail", False),
}
ONE = ("step", "temp", "epair", "emol", "etotal", "press")
EXTENSIVE = {"pe", "ke", "etotal", "evdwl", "epair", "emol", "enthalpy", "ecouple", "econserve",
             "ebond", "eangle", "edihed", "eimp", "ecoul", "elong", "etail"}


def header_name(keyword: str) -> str:
    if keyword.startswith(("v_", "c_", "f_")):  # LAMMPS prints references as written
        return keyword
    return THERMO_KEYWORDS[keyword][0]


def is_int_keyword(keyword: str) -> bool:
    return not keyword.startswith(("v_", "c_", "f_")) and THERMO_KEYWORDS[keyword][1]


def thermo_header(keywords) -> str:
    cols = []
    for k in keywords:
        name, is_int = header_name(k), is_int_keyword(k)
        cols.append(f"{name:^11}" if is_int else f"{name:^14}")
    return " ".join(cols)


def format_thermo_value(value, is_int: bool) -> str:
    if is_int:
        return f"{int(value):10d} "
    return format(float(value), "< 14.8g")


def thermo_row(keywords, values) -> str:
    return " ".join(format_thermo_value(v, is_int_keyword(k)) for k, v in zip(keywords, values))


# The text sink is engine-level (the run loop writes to it); re-exported for the LAMMPS layer.
from ..textout import Output  # noqa: E402,F401


def _stat_line(name, value):
    return f"{name:<11}{value:11.6g} ave {value:11.6g} max {value:11.6g} min\nHistogram: 1 0 0 0 0 0 0 0 0 0"


def performance_line(loop_time, nsteps, natoms, dt, units=None):
    """LAMMPS's Performance line: simulated time per day in the unit style's time (tau/day in
    lj, fs/day in electron, ns/day elsewhere; none in si and cgs). None when nothing is printed."""
    name = units.name if units is not None else "lj"
    one_fs = units.femtosecond if units is not None else 1.0
    if loop_time <= 0.0 or nsteps <= 0 or name in ("si", "cgs"):
        return None
    t_step = loop_time / nsteps
    step_t = 1.0 / t_step
    atom_steps = step_t * natoms
    # LAMMPS switches the prefix with the magnitude (seen: katom below a million, Matom above).
    scaled = f"{atom_steps / 1e3:.3f} katom-step/s" if atom_steps < 1e6 else f"{atom_steps / 1e6:.3f} Matom-step/s"
    rate = f"{step_t:.3f} timesteps/s, {scaled}"
    if name == "lj":
        return f"Performance: {24.0 * 3600.0 / t_step * dt / one_fs:.3f} tau/day, {rate}"
    if name == "electron":
        hrs_fs = t_step / dt * one_fs / 3600.0
        fs_day = 24.0 * 3600.0 / t_step * dt / one_fs
        return f"Performance: {fs_day:.3f} fs/day, {hrs_fs:.3f} hours/fs, {rate}"
    hrs_ns = t_step / dt * 1000000.0 * one_fs / 3600.0
    ns_day = 24.0 * 3600.0 / t_step * dt / one_fs / 1000000.0
    return f"Performance: {ns_day:.3f} ns/day, {hrs_ns:.3f} hours/ns, {rate}"


def run_summary(*, loop_time, nsteps, natoms, nthreads, dt, timers, cpu_fraction, nghost,
                nneigh, builds, dangerous, dist_check, units=None) -> str:
    """The block LAMMPS prints after a run: loop time, performance, timing, neighbour stats."""
    lines = [f"Loop time of {loop_time:.6g} on {nthreads} procs for {nsteps} steps with {natoms} atoms", ""]
    perf = performance_line(loop_time, nsteps, natoms, dt, units)
    if perf is not None:
        lines.append(perf)
    lines.append(f"{100.0 * cpu_fraction:.1f}% CPU use with 1 MPI tasks x {nthreads} OpenMP threads")
    lines += ["", "MPI task timing breakdown:",
              "Section |  min time  |  avg time  |  max time  |%varavg| %total",
              "---------------------------------------------------------------"]
    total = loop_time if loop_time > 0 else 1.0
    other = loop_time - sum(timers.values())
    for name in ("Pair", "Neigh", "Comm", "Output", "Modify"):
        t = timers.get(name, 0.0)
        lines.append(f"{name:<8}| {t:<10.5g} | {t:<10.5g} | {t:<10.5g} |{0.0:6.1f} |{100.0 * t / total:6.2f}")
    other = max(other, 0.0)
    lines.append(f"{'Other':<8}|            | {other:<10.5g} |            |       |{100.0 * other / total:6.2f}")
    lines += ["", _stat_line("Nlocal:", natoms), _stat_line("Nghost:", nghost), _stat_line("Neighs:", nneigh), ""]
    lines.append(f"Total # of neighbors = {nneigh}")
    lines.append(f"Ave neighs/atom = {nneigh / natoms if natoms else 0.0:.8g}")
    lines.append(f"Neighbor list builds = {builds}")
    lines.append(f"Dangerous builds = {dangerous}" if dist_check else "Dangerous builds not checked")
    return "\n".join(lines)


def wall_time(seconds: float) -> str:
    s = int(seconds)
    return f"Total wall time: {s // 3600}:{(s % 3600) // 60:02d}:{s % 60:02d}"


class Stopwatch:
    def __init__(self):
        self.t0 = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0
