"""Verdict table (screen), report.json, report.md and PNG plots of one validation."""
from __future__ import annotations

import json
import math
import os
from dataclasses import asdict

import numpy as np


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else str(v)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def verdict_table(rep) -> str:
    rows = [("check", "value", "limit", "verdict")]
    for c in rep.checks:
        rows.append((c.name, c.value, c.limit, "PASS" if c.passed else "FAIL"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = []
    for k, r in enumerate(rows):
        lines.append("  ".join(s.ljust(w) for s, w in zip(r, widths)).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    lines.append("")
    lines.append(f"{'PASSED' if rep.passed else 'FAILED'}: {sum(c.passed for c in rep.checks)} of {len(rep.checks)} checks"
                 f" ({os.path.basename(rep.input)}, {rep.details['system']['natoms']} atoms, "
                 f"{rep.protocol['steps']} steps, mdgpu {rep.backend}/{rep.precision})")
    return "\n".join(lines)


def markdown(rep) -> str:
    d, p, t = rep.details, rep.protocol, rep.tolerances
    out = [f"# Validation of `{os.path.basename(rep.input)}` against LAMMPS", ""]
    var = " ".join(f"-var {k} {' '.join(v)}" for k, v in rep.variables.items())
    out += [f"Input `{rep.input}` {var}".rstrip() + f"; mdgpu backend {rep.backend}, precision {rep.precision}.",
            f"{d['system']['natoms']} atoms, {d['system']['ntypes']} type(s), box "
            f"{' x '.join(f'{x:.4g}' for x in d['system']['box'])}, dt {d['system']['dt']:g}, "
            f"largest cutoff {d['system']['cutoff']:g}.", "",
            f"Protocol: both engines run the script's set-up, then run 0 (snapshot), run {p['snapshot_step']} "
            f"(snapshot), thermo every step to step {p['early_steps']}, then to step {p['steps']} with thermo every "
            f"{p['thermo_every']} and a dump every {p['dump_every']} steps. Statistics, drift and g(r) use steps >= "
            f"{p['equilibration']}.", "",
            f"**Verdict: {'PASSED' if rep.passed else 'FAILED'}**", "",
            "| check | value | limit | verdict |", "|---|---|---|---|"]
    for c in rep.checks:
        out.append(f"| {c.name} | {c.value} | {c.limit} | {'pass' if c.passed else '**FAIL**'} |")
    out += ["", "## How each verdict is made", "",
            f"- Snapshots: thermo values read through the lammps module (`get_thermo`) and mdgpu's API, in double; "
            f"relative error |a-b|/max(|b|,1); per-atom force error |df_i|/max(|f_i|, 1e-3 max|f|, 0.01). Limit "
            f"{t['snapshot']:.0e}.",
            f"- Divergence: thermo every step; the engines differ at a step when PE, KE, TotEng or P differ by more "
            f"than {t['divergence']:.0e} relative (scale max(|a|,|b|,1)). Chaos amplifies round-off, so some step "
            f"always comes; the check asks that it is not before step {t['min_divergence_step']}.",
            f"- Means: {t['nblocks']} contiguous blocks per engine; standard error = std(block means)/sqrt(blocks). "
            f"Pass when |diff| <= k sqrt(ea^2+eb^2), **k = {t['k_mean']:g}**.",
            f"- Drift: least-squares slope of econserve (TotEng plus the thermostat's reservoir; TotEng under fix nve) per atom against time; pass when |drift mdgpu| <= "
            f"max({t['drift_factor']:g} |drift LAMMPS|, {t['drift_abs']:g}).",
            f"- g(r): MDAnalysis InterRDF on each engine's dump (read with MDAnalysis's LAMMPSDUMP reader), per type "
            f"pair, {t['nblocks']} blocks of frames for the per-bin noise; z = |diff|/sqrt(ea^2+eb^2) per bin; "
            f"limit = Student-t quantile (2(blocks-1) dof) at a Bonferroni-corrected two-sided "
            f"{t['rdf_alpha']:g} over all compared bins.", ""]
    out += ["## Figures", "", f"Wall time: LAMMPS {d['wall']['lammps']:.1f} s, mdgpu {d['wall']['mdgpu']:.1f} s "
            "(run side by side).", ""]
    s0 = d["step0"]
    out += ["Step 0 (LAMMPS | mdgpu | rel. error):", "", "| quantity | LAMMPS | mdgpu | rel. error |", "|---|---|---|---|"]
    for k, (a, b) in s0["values"].items():
        out.append(f"| {k} | {a:.17g} | {b:.17g} | {s0['rel'][k]:.2e} |")
    out.append(f"| forces (max rel.) | max abs {s0['force_max']:.3g} | | {s0['force_rel']:.2e} |")
    out.append("")
    out += ["Production means:", "", "| quantity | LAMMPS | mdgpu | diff | diff / sigma |", "|---|---|---|---|---|"]
    for k, m in d["means"].items():
        out.append(f"| {k} | {m['mean_a']:.6f} ± {m['err_a']:.1e} | {m['mean_b']:.6f} ± {m['err_b']:.1e} | "
                   f"{m['diff']:.2e} | {m['z']:.2f} |")
    out.append("")
    if d.get("setup", {}).get("dropped") or d.get("setup", {}).get("ignored"):
        out += ["Left out of the input (the protocol replaces them):", ""]
        out += [f"- line {n}: `{txt}`" for n, txt in d["setup"]["dropped"] + d["setup"]["ignored"]]
        out.append("")
    if d["setup"].get("mdgpu_variables") or d["setup"].get("mdgpu_commands"):
        out += [f"Planted in mdgpu only: variables {d['setup']['mdgpu_variables']}, commands "
                f"{d['setup']['mdgpu_commands']}", ""]
    out += ["![thermo](thermo.png)", ""]
    if d.get("rdf"):
        out += ["![rdf](rdf.png)", ""]
    return "\n".join(out) + "\n"


def plots(rep):
    from ..plotting import offscreen as plt
    d = rep.details
    sa, sb = d["series"]["lammps"], d["series"]["mdgpu"]
    fig, axes = plt.subplots(3, 2, figsize=(11, 9))
    dt = d["system"]["dt"]
    for ax, col in zip(axes.flat, ("PotEng", "KinEng", "TotEng", "Press", "Econserve")):
        ax.plot(np.array(sa["Step"]) * dt, sa[col], lw=1.2, label="LAMMPS")
        ax.plot(np.array(sb["Step"]) * dt, sb[col], lw=0.8, ls="--", label="mdgpu")
        ax.axvline(rep.protocol["equilibration"] * dt, color="grey", lw=0.6)
        ax.set_xlabel("time (tau)")
        ax.set_ylabel(col)
    axes[0, 0].legend()
    ax = axes[2, 1]
    div = d["divergence"]
    rel = np.maximum(np.array(div["rel"]), 1e-18)
    ax.semilogy(div["steps"], rel, lw=0.8)
    ax.axhline(div["tol"], color="red", lw=0.6, label="tolerance")
    ax.set_xlabel("step")
    ax.set_ylabel("max rel. thermo difference")
    ax.legend()
    fig.suptitle(f"{os.path.basename(rep.input)}: thermo, LAMMPS vs mdgpu")
    fig.tight_layout()
    fig.savefig(os.path.join(rep.out_dir, "thermo.png"), dpi=90)
    plt.close(fig)
    if not d.get("rdf"):
        return
    pairs = d["rdf"]["pairs"]
    fig, axes = plt.subplots(2, len(pairs), figsize=(4.5 * len(pairs), 6), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1.4]}, sharex="col")
    for k, (key, p) in enumerate(pairs.items()):
        r = np.array(p["bins"])
        ga, gb = np.array(p["g_lammps"]), np.array(p["g_mdgpu"])
        noise = np.hypot(p["err_lammps"], p["err_mdgpu"])
        axes[0, k].plot(r, ga, lw=1.2, label="LAMMPS")
        axes[0, k].plot(r, gb, lw=0.8, ls="--", label="mdgpu")
        axes[0, k].set_title(f"g(r) type pair {key}")
        axes[0, k].legend()
        axes[1, k].fill_between(r, -d["rdf"]["threshold"] * noise, d["rdf"]["threshold"] * noise, color="0.85",
                                label="limit")
        axes[1, k].fill_between(r, -noise, noise, color="0.65", label="1 sigma")
        axes[1, k].plot(r, gb - ga, lw=0.8, color="k")
        axes[1, k].set_xlabel("r (sigma)")
        axes[1, k].set_ylabel("mdgpu - LAMMPS")
        axes[1, k].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(rep.out_dir, "rdf.png"), dpi=90)
    plt.close(fig)


def write_report(rep):
    data = {"input": rep.input, "variables": rep.variables, "backend": rep.backend, "precision": rep.precision,
            "passed": rep.passed, "protocol": rep.protocol, "tolerances": rep.tolerances,
            "checks": [asdict(c) for c in rep.checks], "figures": rep.figures(), "details": rep.details}
    with open(os.path.join(rep.out_dir, "report.json"), "w") as fh:
        json.dump(_jsonable(data), fh, indent=1)
    with open(os.path.join(rep.out_dir, "report.md"), "w") as fh:
        fh.write(markdown(rep))
    plots(rep)
