"""The compute command and the global computes (temp, temp/partial, temp/com, temp/region,
ke, pe, pressure, count/type) against LAMMPS (the lammps module, same process): the printed
rows of inputs/in.computes (thermostats through fix_modify temp, thermo_modify temp, c_/f_
keywords), each style's scalar and vector against extract_compute, LAMMPS's refusals as
one-line errors, the cost rule (no energy or virial for a thermo that prints none), and the
cuda backend under the CUDA simulator (cuda_sim_compute_core.py, run by test_cuda_simulator.py)."""
import os
import subprocess
import sys

import numpy as np
import pytest
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR

import mdgpu
from conftest import INPUTS, lammps_run, script_error, write
from test_lammps_agreement import _thermo_rows

HERE = os.path.dirname(os.path.abspath(__file__))


def test_in_computes_rows_digit_for_digit(tmp_path):
    """100 steps of inputs/in.computes: every printed row equals LAMMPS's, character for character."""
    path = os.path.join(INPUTS, "in.computes")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(open(path).read(), log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu.Simulation.from_lammps(path, backend="cpu", log=str(ours)).close()
    ref, got = _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())
    assert len(ref) == 12  # header + steps 0, 10, ..., 100
    assert "c_thermo_press[1]" in ref[0] and "c_tyz[2]" in ref[0]
    assert got == ref


STYLES = """
units lj
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 2 box
create_atoms 1 box
mass 1 1.0
mass 2 2.0
region lower block INF INF INF INF INF 2.0
group lower region lower
set group lower type 2
velocity all create 1.3 4928 loop geom
velocity all ramp vx 0.0 0.8 z 0.0 4.0 sum yes
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
compute t lower temp
compute tp all temp/partial 1 0 1
compute tc lower temp/com
compute tr all temp/region lower
compute k lower ke
compute e all pe
compute p all pressure tc
compute pv all pressure NULL pair
compute pk all pressure thermo_temp ke
compute ct all count/type atom
compute_modify t extra/dof 1
fix 1 all nve
thermo_style custom step temp pe press c_e c_p c_pv c_pk
thermo 10
run 20
"""


def test_each_style_equals_lammps_extract_compute(tmp_path):
    """Scalar and vector of every style after 20 steps: mdgpu's equal LAMMPS's to 1e-10."""
    lmp = lammps_run(STYLES)
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, STYLES), backend="cpu")
    checked = 0
    for cid, comp in sim.computes.items():
        if comp.scalar_flag:
            ref = lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)
            np.testing.assert_allclose(comp.scalar(sim), ref, rtol=1e-10, atol=1e-12, err_msg=cid)
            checked += 1
        if comp.vector_flag:
            ref = np.array(lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR))
            np.testing.assert_allclose(comp.vector(sim), ref, rtol=1e-10, atol=1e-12, err_msg=cid)
            checked += 1
    lmp.close()
    assert checked == 22  # 13 computes (3 of them thermo's): 12 scalars, 10 vectors
    # the computes differ from one another (the comparison is not of one number many times)
    assert len({round(sim.computes[c].scalar(sim), 9) for c in ("t", "tp", "tc", "tr")}) == 4


BASE = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
region half block INF INF INF INF INF 1.5
group half region half
velocity all create 1.4 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
"""

ERRORS = [
    ("compute 1-a all temp", "compute", "Compute ID 1-a must only have alphanumeric or underscore characters"),
    ("compute a nogroup temp", "compute", "Group ID nogroup requested by compute temp does not exist"),
    ("compute a all foo/bar", "compute", "Unrecognized compute style 'foo/bar'"),
    ("compute a all temp/drude", "compute", "compute style temp/drude is not supported by mdgpu"),
    ("compute thermo_temp all temp", "compute", "Reuse of compute ID 'thermo_temp'"),
    ("compute a half pe", "compute", "Compute pe must use group all"),
    ("compute a all pe pair foo", "compute", "Unknown compute pe keyword foo"),
    ("compute a all pressure NULL", "compute", "Compute pressure requires temperature ID to include kinetic energy"),
    ("compute a all pressure xx", "compute", "Could not find compute pressure temperature ID xx"),
    ("compute a all pressure thermo_pe", "compute", "Compute pressure temperature ID thermo_pe does not compute temperature"),
    ("compute a all temp/partial 1 0 2", "compute", "Illegal compute temp/partial command"),
    ("compute a all temp/region nor", "compute", "Region nor for compute temp/region does not exist"),
    ("uncompute zz", "uncompute", "Could not find compute ID zz to delete"),
    ("compute_modify zz extra/dof 2", "compute_modify", "Could not find compute_modify ID zz"),
    ("compute_modify thermo_temp foo 2", "compute_modify", "Compute thermo_temp temp does not support compute_modify foo command"),
    ("thermo_style custom step c_zz\nrun 0", "run", "Could not find thermo custom compute ID: zz"),
    ("thermo_style custom step c_thermo_pe[1]\nrun 0", "run", "Thermo custom compute thermo_pe does not compute a vector"),
    ("thermo_style custom step c_thermo_temp[7]\nrun 0", "run", "Thermo custom compute thermo_temp vector is accessed out-of-range"),
    ("compute c all count/type atom\nthermo_style custom step c_c\nrun 0", "run", "Thermo custom compute c does not compute a scalar"),
    ("thermo_style custom step f_1\nrun 0", "run", "Thermo custom fix 1 does not compute a scalar"),
    ("thermo_style custom step f_zz\nrun 0", "run", "Could not find thermo custom fix ID: zz"),
    ("thermo_modify temp zz", "thermo_modify", "Could not find thermo_modify temperature compute zz"),
    ("thermo_modify temp thermo_pe", "thermo_modify", "Thermo_modify compute thermo_pe does not compute temperature"),
    ("thermo_modify press thermo_temp", "thermo_modify", "Thermo_modify compute thermo_temp does not compute pressure"),
    ("fix 2 all nvt temp 1 1 1\nfix_modify 2 temp thermo_pe", "fix_modify", "Fix_modify temperature ID thermo_pe does not compute temperature"),
    ("fix 2 all nvt temp 1 1 1\nfix_modify 2 temp zz", "fix_modify", "Could not find fix_modify temperature ID zz"),
    ("fix_modify 1 temp thermo_temp", "fix_modify", "Fix 1 nve does not support fix_modify temp command"),
    ("fix_modify 9 temp thermo_temp", "fix_modify", "Could not find fix_modify ID 9"),
    ("fix 2 all temp/rescale 1 1.0 1.0 0.1 1.0\nfix_modify 2 temp zz", "fix_modify", "Could not find fix_modify temperature compute zz"),
]


@pytest.mark.parametrize("extra,command,message", ERRORS, ids=[e[2][:40] for e in ERRORS])
def test_refusals_as_lammps(tmp_path, extra, command, message):
    """Each misuse: LAMMPS refuses it (checked here) and mdgpu with the same one line."""
    if "not supported by mdgpu" not in message:
        lmp = mdgpu.lammps_engine.new_lammps(log="none")
        with pytest.raises(Exception) as err:
            lmp.commands_string(BASE + extra)
        lmp.close()
        assert message in str(err.value)
    path = write(tmp_path, BASE + extra)
    lineno = len((BASE + extra).splitlines())
    assert script_error(path) == f"{path}:{lineno}: {command}: {message}"


COST = BASE.replace("fix 1 all nve", """
compute tp all temp/partial 1 1 0
compute e all pe
fix 1 all nvt temp 1.0 1.0 0.5
fix_modify 1 temp tp
{thermo}
thermo 5
run 20
""")


def _force_flags(tmp_path, monkeypatch, thermo):
    from mdgpu.backends.cpu import CPUBackend
    calls = []
    orig = CPUBackend.compute_forces

    def spy(self, state, energy, virial, **kw):
        calls.append((energy, virial))
        return orig(self, state, energy, virial, **kw)
    monkeypatch.setattr(CPUBackend, "compute_forces", spy)
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, COST.format(thermo=thermo)), backend="cpu")
    return calls, sim


def test_cost_rule_temperatures_need_no_energy_or_virial(tmp_path, monkeypatch):
    """Thermo of step, temp and a temp/partial used by the thermostat: no evaluation of the
    21 computes energy or virial."""
    calls, sim = _force_flags(tmp_path, monkeypatch, "thermo_style custom step temp c_tp")
    assert len(calls) == 21
    assert not any(e or v for e, v in calls)
    assert len(sim.thermo["c_tp"]) == 5


def test_cost_rule_compute_pe_asks_energy_on_printed_steps_only(tmp_path, monkeypatch):
    """c_e (compute pe) in thermo: energy on the 5 printed steps, never the virial."""
    calls, _ = _force_flags(tmp_path, monkeypatch, "thermo_style custom step c_e")
    assert [k for k, (e, _) in enumerate(calls) if e] == [0, 5, 10, 15, 20]
    assert not any(v for _, v in calls)
    calls, _ = _force_flags(tmp_path, monkeypatch, "thermo_style custom step c_thermo_press[2]")
    assert [k for k, (_, v) in enumerate(calls) if v] == [0, 5, 10, 15, 20]


def test_thermo_keyword_between_runs_as_lammps(tmp_path):
    """thermo_temp read between runs (a variable of the temp keyword) gives what LAMMPS
    gives: the value of the compute's last invocation at this step (1.4, though velocity
    scale has changed the state since), the new temperature after the next run's set-up."""
    text = BASE + ("run 0\nvelocity all scale 2.0\nvariable t equal temp\nprint \"T=${t}\"\n"
                   "run 0 post no\nprint \"T=${t}\"\n")
    lmp_log, log = tmp_path / "log.lammps", tmp_path / "log"
    lammps_run(text, log=str(lmp_log)).close()
    mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(log)).close()

    def printed(path):
        return [ln for ln in path.read_text().splitlines() if ln.startswith("T=")]
    assert printed(lmp_log) == ["T=1.4", "T=2"]
    assert printed(log) == printed(lmp_log)


def test_compute_programs_compile_for_the_device():
    """Every scalar program a compute style runs compiles as the one-thread device kernel."""
    from numba import cuda, float64, types

    from mdgpu import styles
    from mdgpu.backends.cuda.groups import program_kernel
    from test_cuda_ptx import CCS
    programs = {p for cls in styles.load("compute").values() for p in getattr(cls, "programs", ())}
    assert len(programs) >= 5
    sig = (types.Array(float64, 1, "C"), float64, float64)
    for p in programs:
        ptx = cuda.compile_ptx(program_kernel(p), sig, cc=CCS[0])[0]
        assert ".entry" in ptx, p.__name__


