"""minimize / min_style / min_modify against LAMMPS (the lammps module, same inputs): printed
rows, stopping criterion, iteration and force-evaluation counts, energies; LAMMPS's refusals;
the reference backend against cpu; the cuda backend under the simulator (cuda_sim_minimize.py)."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import mdgpu
from mdgpu.lammps_engine import new_lammps

from conftest import INPUTS, ROOT, script_error, write

VACANCY = os.path.join(INPUTS, "in.minimize_vacancy")
GAS = os.path.join(INPUTS, "in.minimize_gas")


def parse_log(path):
    """(thermo rows as text, {stats name: text}) of the last minimisation in a log."""
    lines = open(path).read().splitlines()
    rows, stats, on = [], {}, False
    for k, ln in enumerate(lines):
        if ln.strip().startswith("Step "):
            rows, on = [], True
            continue
        if ln.startswith("Loop time"):
            on = False
        if on and re.match(r"^\s+\d+\s", ln):
            rows.append(ln.rstrip())
        m = re.match(r"^  (Stopping criterion|Iterations, force evaluations|Force two-norm initial, final"
                     r"|Force max component initial, final|Final line search alpha, max atom move) = (.*)$", ln)
        if m:
            stats[m.group(1)] = m.group(2).strip()
        if ln.startswith("  Energy initial, next-to-last, final"):
            stats["energies"] = [float(v) for v in lines[k + 1].split()]
    return rows, stats


def run_both(tmp_path, path, variables, backend="cpu"):
    args = []
    for k, v in variables.items():
        args += ["-var", k, str(v)]
    lmp_log, md_log = str(tmp_path / "lammps.log"), str(tmp_path / "mdgpu.log")
    lmp = new_lammps(log=lmp_log, extra=args)
    lmp.file(path)
    lmp.close()
    mdgpu.Simulation.from_lammps(path, variables=variables, backend=backend, log=md_log).close()
    return parse_log(lmp_log), parse_log(md_log)


# (input, variables, rows equal to LAMMPS's digit for digit)
CASES = [
    (VACANCY, {"style": "cg"}, True),
    (VACANCY, {"style": "cg", "line": "backtrack"}, True),
    (VACANCY, {"style": "cg", "line": "forcezero"}, True),
    (VACANCY, {"style": "sd", "etol": 1e-6}, True),
    (VACANCY, {"style": "fire"}, True),
    (VACANCY, {"style": "quickmin"}, False),
    (GAS, {"style": "cg"}, True),
    (GAS, {"style": "sd"}, True),
    (GAS, {"style": "fire"}, True),
    (GAS, {"style": "quickmin"}, True),
]


@pytest.mark.parametrize("path,variables,exact", CASES,
                         ids=[f"{os.path.basename(c[0])}-{'-'.join(map(str, c[1].values()))}" for c in CASES])
def test_minimize_matches_lammps(tmp_path, path, variables, exact):
    (lrows, lstats), (mrows, mstats) = run_both(tmp_path, path, variables)
    assert len(lrows) > 2
    for key in ("Stopping criterion", "Iterations, force evaluations"):
        assert mstats[key] == lstats[key], key
    np.testing.assert_allclose(mstats["energies"], lstats["energies"], rtol=1e-11)
    assert len(mrows) == len(lrows)
    if exact:
        assert mrows == lrows
    else:
        # quickmin's last rows: temperatures of ~1e-10 carry the rounding of the positions
        # (relative 1e-7); every energy and pressure agrees to the printed digits but the last.
        lv = np.array([[float(w) for w in r.split()] for r in lrows])
        mv = np.array([[float(w) for w in r.split()] for r in mrows])
        np.testing.assert_array_equal(mv[:, 0], lv[:, 0])
        np.testing.assert_allclose(mv[:, 2:], lv[:, 2:], rtol=2e-7, atol=1e-7)
        np.testing.assert_allclose(mv[:, 1], lv[:, 1], rtol=0.1, atol=1e-9)


def test_minimize_block_layout(tmp_path):
    """The Minimization stats block and the loop line read as LAMMPS's."""
    (_, lstats), (_, mstats) = run_both(tmp_path, VACANCY, {"style": "cg"})
    for key in ("Force two-norm initial, final", "Force max component initial, final",
                "Final line search alpha, max atom move"):
        assert mstats[key] == lstats[key], key


def test_setforce_applies_during_minimize(tmp_path):
    text = open(VACANCY).read().replace("thermo 5", "thermo 5\nfix hold all setforce 0.0 NULL NULL")
    path = write(tmp_path, text, "in.setforce")
    (lrows, lstats), (mrows, mstats) = run_both(tmp_path, path, {"style": "cg"})
    assert mstats["Iterations, force evaluations"] == lstats["Iterations, force evaluations"]
    assert mrows == lrows


def test_reference_equals_cpu(tmp_path):
    text = """
        units lj
        lattice fcc 0.8442
        region box block 0 2 0 2 0 2
        create_box 1 box
        create_atoms 1 box
        mass 1 1.0
        pair_style lj/cut 2.5
        pair_coeff 1 1 1.0 1.0 2.5
        group gone id 3
        delete_atoms group gone
        displace_atoms all random 0.05 0.05 0.05 777
        thermo 2
        minimize 1e-10 1e-8 200 2000
    """
    path = write(tmp_path, text)
    sims = {b: mdgpu.Simulation.from_lammps(path, backend=b) for b in ("reference", "cpu")}
    ref, cpu = sims["reference"], sims["cpu"]
    assert ref.step == cpu.step > 5
    np.testing.assert_allclose(ref.thermo["E_pair"], cpu.thermo["E_pair"], rtol=1e-10)
    np.testing.assert_allclose(ref.positions, cpu.positions, atol=1e-8)


BASE = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
"""


@pytest.mark.parametrize("line,error", [
    ("minimize -1 1e-6 10 100", "Illegal minimize energy tolerance: -1"),
    ("minimize 0 -1e-06 10 100", "Illegal minimize force tolerance: -1e-06"),
    ("minimize 0 1e-6 10", "Illegal minimize command: expected 4 arguments but found 3"),
    ("minimize 0 1e-6 -5 100", "Too many iterations"),
    ("minimize 0 1e-6 5.5 100", "Expected integer parameter instead of '5.5' in input script or data file"),
    ("min_modify foo 1", "Illegal fix_modify command"),
    ("min_modify", "Illegal min_modify command"),
    ("min_modify dmax", "Illegal min_modify command"),
    ("min_modify line foo", "Illegal min_modify command"),
    ("min_modify norm foo", "Illegal min_modify command"),
    ("min_modify integrator foo", "Illegal min_modify command"),
    ("min_modify halfstepback maybe", "Expected boolean parameter instead of 'maybe' in input script or data file"),
    ("min_modify dmax abc", "Expected floating point parameter instead of 'abc' in input script or data file"),
    ("min_style foo", "Unknown minimize style foo"),
])
def test_refusals_as_lammps(tmp_path, line, error):
    path = write(tmp_path, BASE + line + "\n")
    lmp = new_lammps()
    with pytest.raises(Exception) as lerr:
        lmp.file(path)
    lmp.close()
    assert error in str(lerr.value)
    assert script_error(path).endswith(error)


def test_not_supported(tmp_path):
    path = write(tmp_path, BASE + "min_style hftn\n")
    assert script_error(path).endswith("min_style hftn is not supported by mdgpu")


