"""cuda backend under the CUDA simulator with fix ave/time, vector, print, ave/histo, ave/atom,
ave/correlate and group functions in variables, against the cpu backend (run by test_averages.py in a subprocess with
NUMBA_ENABLE_CUDASIM=1). 32 atoms, 20 steps: the simulator runs each thread as Python."""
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
create_box 1 box
create_atoms 1 box
mass 1 1.0
region left block 0 1 INF INF INF INF
group left region left
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
variable t equal temp
variable e equal pe
variable xc equal xcm(left,x)
variable kl equal ke(left)
variable g equal gyration(left)+bound(left,xmax)+vcm(left,y)+fcm(left,z)
fix a all ave/time 2 3 10 v_t v_e v_xc v_kl v_g file ave.txt format " %.8g"
fix b all ave/time 5 2 10 v_kl ave running file run.txt format " %.8g"
fix v all vector 5 v_kl
fix p all print 10 "step $(step) $(v_g:%.8f)" file print.txt screen no
fix h all ave/histo 5 2 10 -2 2 8 vx vz mode vector file histo.txt beyond end
fix at left ave/atom 5 2 10 vy fx
fix cr all ave/correlate 2 3 10 v_kl v_xc type full file corr.txt
dump d all custom 10 atoms.txt id f_at[1] f_at[2]
dump_modify d sort id format float %.8g
variable s equal slope(f_v)
variable a1 equal f_a[2]
thermo_style custom step temp pe v_s v_a1 v_xc v_g
thermo 10
run 20
"""


def test_cuda_averages_equal_cpu(tmp_path, monkeypatch):
    sims, files = {}, {}
    for backend in ("cpu", "cuda"):
        d = tmp_path / backend
        d.mkdir()
        monkeypatch.chdir(d)
        (d / "in.case").write_text(CASE)
        sims[backend] = mdgpu.Simulation.from_lammps(str(d / "in.case"), backend=backend)
        sims[backend].close()
        files[backend] = {n: (d / n).read_text() for n in ("ave.txt", "run.txt", "print.txt", "histo.txt", "corr.txt", "atoms.txt")}
    cpu, gpu = sims["cpu"], sims["cuda"]
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    for name, text in files["cpu"].items():
        assert text.count("\n") >= 3, name
        if name != "histo.txt":
            assert files["cuda"][name] == text, name
            continue
        # the histogram's min/max carry all 17 digits: compared to 1e-12, the rest exactly
        for a, b in zip(text.splitlines(), files["cuda"][name].splitlines(), strict=True):
            wa, wb = a.split(), b.split()
            if len(wa) == 6 and not a.startswith("#"):
                assert wa[:4] == wb[:4]
                np.testing.assert_allclose([float(x) for x in wb[4:]], [float(x) for x in wa[4:]], rtol=1e-12)
            else:
                assert a == b
