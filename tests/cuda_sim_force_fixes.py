"""cuda backend under the CUDA simulator with fix setforce, addforce and aveforce, against the
cpu backend (run by test_force_fixes.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny
systems: the simulator runs each thread as Python."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# 64-atom fcc column: a frozen bottom layer, a driven top layer (every 2 steps), a slab at rest
# moved as one plate by aveforce (the group force sum on the device).
COLUMN = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
region bottom block INF INF INF INF INF 0.9
region top block INF INF INF INF 3.0 INF
region slab block INF INF INF INF 1.5 2.4
group bottom region bottom
group top region top
group slab region slab
velocity all create 1.2 87287 loop geom
velocity bottom set 0.0 0.0 0.0
velocity slab set 0.0 0.0 0.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 bottom setforce 0.0 NULL 0.0
fix 3 top addforce 0.4 0.0 -0.1 every 2
fix 4 slab aveforce NULL 0.0 0.05
thermo_style custom step temp pe etotal press pxx pzz
thermo 5
run 20
"""

# 2-D sheet (30 atoms): enforce2d, then setforce and aveforce in the plane.
SHEET = """
units lj
dimension 2
region box block 0 7 0 7 -0.5 0.5 units box
create_box 1 box
create_atoms 1 random 30 4321 NULL overlap 1.0 maxtry 100 units box
mass 1 1.0
region low block INF INF INF 2.0 INF INF units box
group low region low
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
neigh_modify every 1 delay 0 check yes
fix 1 all nve
fix 2 all enforce2d
fix 3 low aveforce 0.1 NULL NULL
fix 4 all addforce 0.0 -0.05 0.0
thermo_style custom step temp pe etotal press
thermo 5
run 20
"""


# Hot gas between reflecting walls (EDGE x faces, z walls in lattice spacings), y periodic.
WALLBOX = """
units lj
boundary f p f
lattice fcc 0.5
region box block 0 2 0 2 0 3
create_box 1 box
region inner block INF INF INF INF 0.5 2.2
create_atoms 1 region inner
mass 1 1.0
velocity all create 3.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all wall/reflect xlo EDGE xhi EDGE zlo 0.4 zhi 2.4
thermo_style custom step temp pe etotal press pxx pzz atoms
thermo 5
run 20
"""


def _both(tmp_path, text):
    path = tmp_path / "in.case"
    path.write_text(text)
    return [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]


@pytest.mark.parametrize("text", [COLUMN, SHEET, WALLBOX], ids=["3d-column", "2d-sheet", "wall-reflect"])
def test_cuda_equals_cpu(tmp_path, text):
    cpu, gpu = _both(tmp_path, text)
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.forces, cpu.forces, rtol=0, atol=1e-10)


# Fixed faces read the lost-atom count back at every build (the boundary's cost, not the
# walls'): the transfer check puts the walls in shrink-wrapped (m) dimensions.
@pytest.mark.parametrize("text", [COLUMN, WALLBOX.replace("boundary f p f", "boundary m p m")],
                         ids=["3d-column", "wall-reflect"])
def test_force_fix_steps_move_nothing_between_host_and_device(tmp_path, monkeypatch, text):
    """The column (setforce, addforce every 2, aveforce) and the walls: no host<->device copy
    on a step that prints nothing: the set, the add, the group force sum and the reflection
    all stay on the device."""
    from mdgpu import simulation
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import Transfers
    path = tmp_path / "in.column"
    path.write_text(text.replace("thermo 5", "thermo 10").replace("run 20", "run 14"))
    counter = Transfers(monkeypatch)
    per_step = {}
    orig = simulation.Simulation._thermo_due

    def due(self, step, last_step):
        if step > 1 and step - 1 not in per_step:
            per_step[step - 1] = counter.n - self._t0
        self._t0 = counter.n
        return orig(self, step, last_step)
    monkeypatch.setattr(simulation.Simulation, "_thermo_due", due)
    monkeypatch.setattr(simulation.Simulation, "_t0", 0, raising=False)
    mdgpu.Simulation.from_lammps(str(path), backend="cuda").close()
    quiet = {s: n for s, n in per_step.items() if s not in (10, 11)}
    assert len(quiet) >= 9
    assert all(n == 0 for n in quiet.values()), quiet


def test_force_sum_and_reflect_primitives_equal_host():
    """The primitives these fixes added, on a sub-group: group_reduce "f" (aveforce's force
    sum) and group_reflect (wall/reflect) on the device against the host ones."""
    sys.path.insert(0, os.path.dirname(__file__))
    from cuda_helpers import A_LJ, copy_state, fcc, lj_params, make_state
    from mdgpu.backends.cpu import CPUBackend
    from mdgpu.backends.cuda import CUDABackend
    rng = np.random.default_rng(11)
    L = 3 * A_LJ
    x = np.mod(fcc((3, 3, 3), A_LJ, 0.05, rng), L)
    st = make_state([L] * 3, x, np.ones(len(x), dtype=int), 1, masses=[1.0])
    st.v = rng.normal(0, 1.0, x.shape)
    st.mask[::3] |= 2
    out = []
    for be in (CPUBackend("double"), CUDABackend("double")):
        s = copy_state(st)
        be.attach(s, lj_params(1).tables(), 0.3)
        be.build_neighbors(s)
        be.compute_forces(s, False, False)
        sc = be.scalars(np.zeros(4))
        be.group_reduce(s, 2, "f", sc, 1)
        be.group_reflect(s, 2, 0, False, 0.4 * L)   # lo wall in x
        be.group_reflect(s, 2, 2, True, 0.6 * L)    # hi wall in z
        be.sync_to_host(s)
        o = np.argsort(s.ids)
        out.append((s.x[o], s.v[o], sc.values()[1:4].copy()))
    sel = st.mask[np.argsort(st.ids)] & 2 != 0
    f_host = out[0][2]
    assert np.abs(f_host).max() > 1e-3  # a sub-group's forces do not cancel
    np.testing.assert_allclose(out[1][2], f_host, rtol=1e-12, atol=1e-12)
    for a, b in zip(out[0][:2], out[1][:2]):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-13)
    x0 = st.x[np.argsort(st.ids)]
    assert (x0[sel, 0] < 0.4 * L).sum() > 5 and (x0[sel, 2] > 0.6 * L).sum() > 5  # walls have work
    xs = out[1][0]
    assert (xs[sel, 0] >= 0.4 * L).all() and (xs[sel, 2] <= 0.6 * L).all()
    assert (xs[~sel, 0] < 0.4 * L).any()  # atoms outside the group are left where they are
