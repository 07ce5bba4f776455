"""cuda backend under the CUDA simulator with atom-style variables (compute reduce, dump
custom, fix ave/atom), fix store/state and compute pair/local, against the cpu backend (run by
test_cuda_simulator.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny: 32 atoms, 10 steps."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

CASE = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 2 box
create_atoms 1 box
mass * 1.0
region half block INF INF INF INF INF 1.0
group low region half
set group low type 2
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
neigh_modify delay 0 every 1 check yes
fix 1 all nve
compute pe all pe/atom
variable ek atom 0.5*mass*(vx*vx+vy*vy+vz*vz)
variable mix atom ternary(type==1,c_pe,v_ek)*gmask(low)+x/lx
compute rke all reduce sum v_ek
compute rmix all reduce max v_mix
fix ss all store/state 5 xu vx v_ek com yes
variable back atom f_ss[1]+f_ss[3]
compute rback all reduce sum v_back
fix av all ave/atom 1 5 5 v_mix
variable avm atom f_av
compute ravm all reduce sum v_avm
compute pl all pair/local dist eng force
dump d all custom 5 dump.vars id v_ek v_mix f_ss[2] f_av
dump_modify d sort id
thermo_style custom step temp pe c_rke c_rmix c_rback c_ravm
thermo 5
run 10
"""


def test_cuda_equals_cpu(tmp_path, monkeypatch):
    out = {}
    for b in ("cpu", "cuda"):
        d = tmp_path / b
        d.mkdir()
        monkeypatch.chdir(d)
        (d / "in.case").write_text(CASE)
        sim = mdgpu.Simulation.from_lammps(str(d / "in.case"), backend=b)
        out[b] = (sim, np.sort(sim.computes["pl"].local(sim), axis=0), (d / "dump.vars").read_text())
    (cpu, lc, dc), (gpu, lg, dg) = out["cpu"], out["cuda"]
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    assert len(lc) > 100
    np.testing.assert_allclose(lg, lc, rtol=1e-10, atol=1e-12)
    a = [[float(w) for w in ln.split()] for ln in dc.splitlines() if len(ln.split()) == 5 and ln[0] != "I"]
    b = [[float(w) for w in ln.split()] for ln in dg.splitlines() if len(ln.split()) == 5 and ln[0] != "I"]
    assert len(a) == 3 * 32
    np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-6, atol=1e-9)  # %g: 6 digits
