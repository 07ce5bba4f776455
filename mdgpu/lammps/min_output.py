"""What LAMMPS prints around a minimisation: the set-up lines (fire's parameter table) and,
after it, the loop line, the "Minimization stats:" block and the timing/neighbour block.
Layout LAMMPS's (Min::setup, MinFire::setup_style, Finish); mdgpu-specific lines our own."""
from __future__ import annotations

from ..minimize.base import STOP_STRINGS
from . import log as lmplog


def fmt_number(x) -> str:
    """A number as LAMMPS's fmt prints ``{}``: shortest round-trip digits, no trailing .0."""
    if isinstance(x, (int,)) and not isinstance(x, bool):
        return str(x)
    r = repr(float(x))
    return r[:-2] if r.endswith(".0") else r


def setup_text(sim, mz) -> str:
    lines = [f"Setting up {mz.style} style minimization ...",
             f"  Unit style    : {sim.units.name}", f"  Current step  : {sim.step}"]
    if mz.style == "fire":
        s = mz.settings
        widths = (5, 9, 6, 8, 6, 11, 4, 4, 14, 12, 11)
        names = ("dmax", "delaystep", "dtgrow", "dtshrink", "alpha0", "alphashrink", "tmax", "tmin",
                 "integrator", "halfstepback", "abcfire")
        values = (fmt_number(s.dmax), str(s.delaystep), fmt_number(s.dtgrow), fmt_number(s.dtshrink),
                  fmt_number(s.alpha0), fmt_number(s.alphashrink), fmt_number(s.tmax), fmt_number(s.tmin),
                  s.integrator, "yes" if s.halfstepback else "no", "yes" if s.abcfire else "no")
        lines.append("  Parameters for fire:")
        for row in (names, values):
            lines.append("    " + " ".join(f"{w:^{n}}" for w, n in zip(row, widths)))
    lines.append(f"  mdgpu backend : {sim.backend.name} ({sim.backend.nthreads} threads), "
                 f"{sim.backend.precision} precision")
    return "\n".join(lines)


def stats_text(mz) -> str:
    """LAMMPS's "Minimization stats:" block (energies per atom when thermo normalises)."""
    return "\n".join([
        "Minimization stats:",
        f"  Stopping criterion = {STOP_STRINGS[mz.stop]}",
        "  Energy initial, next-to-last, final = ",
        f"    {mz.einitial:18.15g} {mz.eprevious:18.15g} {mz.efinal:18.15g}",
        f"  Force two-norm initial, final = {mz.fnorm2_init:.8g} {mz.fnorm2_final:.8g}",
        f"  Force max component initial, final = {mz.fnorminf_init:.8g} {mz.fnorminf_final:.8g}",
        f"  Final line search alpha, max atom move = {mz.alpha_final:.8g} "
        f"{mz.alpha_final * mz.fnorminf_final:.8g}",
        f"  Iterations, force evaluations = {mz.niter} {mz.neval}"])


def end_text(sim, mz) -> str:
    be = sim.backend
    loop = mz.loop_time
    cpu = mz.cpu_time / loop / max(1, be.nthreads) if loop > 0 else 1.0
    summary = lmplog.run_summary(
        loop_time=loop, nsteps=mz.niter, natoms=sim.state.natoms, nthreads=be.nthreads, dt=sim.dt,
        timers=sim.stats.timers, cpu_fraction=min(cpu, 1.0), nghost=be.ghost_count(),
        nneigh=be.neighbor_count(), builds=mz.builds, dangerous=mz.dangerous,
        dist_check=sim.neighbor.check, units=sim.units)
    lines = [ln for ln in summary.splitlines() if not ln.startswith("Performance:")]
    # LAMMPS puts the minimisation block after the CPU-use line, before the timing table.
    at = next(i for i, ln in enumerate(lines) if "% CPU use" in ln) + 1
    lines[at:at] = ["", stats_text(mz)]
    lines.append(f"mdgpu evaluated energy and forces {sim.stats.force_evals} times "
                 f"(set-up included), virial on thermo output iterations only")
    lines.append("")
    return "\n".join(lines)


def min_start(sim, mz):
    sim.output.print(setup_text(sim, mz))


def min_end(sim, mz):
    sim.output.print(end_text(sim, mz))
