"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py): a minimisation keeps its
search vectors on the device (backend.min_vectors). cg, sd, fire, quickmin and a box/relax iso
case give the cpu backend's rows, iteration and evaluation counts and final energy; no force
evaluation or iteration copies a per-atom array between host and device (counted at the
simulator's device arrays); a build that reorders atoms during a minimisation permutes the
vectors with them. Tiny: 31 atoms, at most 12 iterations each."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

from numba import cuda  # noqa: E402

import mdgpu  # noqa: E402
from mdgpu.minimize import MinSettings, minimize  # noqa: E402
from mdgpu.minimize.base import Minimizer  # noqa: E402

N = 31  # no control, geometry or reduction array of the backend has this length
CRYSTAL = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut {cut}
pair_coeff 1 1 1.0 1.0 {cut}
neighbor {skin} bin
group gone id 5
delete_atoms group gone
displace_atoms all random 0.1 0.1 0.1 2024
thermo 3
"""
RELAX = CRYSTAL.replace("lattice fcc 0.8442", "lattice fcc 0.95") + """
thermo_style custom step pe press vol lx
fix br all box/relax iso 0.5 vmax 0.002
"""


class Copies:
    """Host<->device transfers of per-atom arrays (a dimension of N) while ``on``."""

    def __init__(self, monkeypatch):
        self.on, self.count, self.nbytes = False, 0, 0
        fake = type(cuda.device_array(1))
        for name in ("copy_to_host", "copy_to_device"):
            orig = getattr(fake, name)
            monkeypatch.setattr(fake, name, self._wrap(orig))
        orig_to_device = cuda.to_device
        monkeypatch.setattr(cuda, "to_device", self._wrap_to_device(orig_to_device))

    def _note(self, shape, nbytes):
        if self.on and N in tuple(shape):
            self.count += 1
            self.nbytes += int(nbytes)

    def _wrap(self, orig):
        def counted(arr, *args, **kwargs):
            self._note(arr.shape, arr.nbytes)
            return orig(arr, *args, **kwargs)
        return counted

    def _wrap_to_device(self, orig):
        def counted(obj, *args, **kwargs):
            a = np.asarray(obj)
            self._note(a.shape, a.nbytes)
            return orig(obj, *args, **kwargs)
        return counted


def count_during_iterations(monkeypatch, copies):
    """Count from the end of the minimiser's set-up to its finish (every iteration, every
    evaluation, the thermo rows and the early-exit evaluation), on the cuda backend only."""
    orig_setup, orig_finish = Minimizer._setup, Minimizer._finish

    def _setup(self):
        orig_setup(self)
        copies.on = self.sim.backend.name == "cuda"

    def _finish(self):
        copies.on = False
        return orig_finish(self)
    monkeypatch.setattr(Minimizer, "_setup", _setup)
    monkeypatch.setattr(Minimizer, "_finish", _finish)


def setup_sim(text, backend, **kwargs):
    sim = mdgpu.Simulation.from_string(text, backend=backend)
    assert sim.state.natoms == N
    for k, v in kwargs.items():
        setattr(sim.backend, k, v)
    return sim


def run_both(text, settings, etol=0.0, ftol=1e-8, maxiter=12, **backend_options):
    out = []
    for backend in ("cpu", "cuda"):
        sim = setup_sim(text, backend, **(backend_options if backend == "cuda" else {}))
        mz = minimize(sim, etol, ftol, maxiter, 200, settings)
        out.append((sim, mz))
    return out


def assert_same(cpu, gpu):
    (cs, cm), (gs, gm) = cpu, gpu
    assert (gm.niter, gm.neval, gm.stop) == (cm.niter, cm.neval, cm.stop)
    assert gs.step == cs.step and cm.niter > 3
    assert set(gs.thermo) == set(cs.thermo)
    for key in cs.thermo:
        np.testing.assert_allclose(gs.thermo[key], cs.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    for name in ("efinal", "eprevious", "fnorm2_final", "fnorminf_final"):
        np.testing.assert_allclose(getattr(gm, name), getattr(cm, name), rtol=1e-10, atol=1e-14, err_msg=name)
    np.testing.assert_allclose(gs.positions, cs.positions, rtol=0, atol=1e-10)


STYLES = [MinSettings(style="cg"), MinSettings(style="sd"), MinSettings(style="cg", line="backtrack"),
          MinSettings(style="fire"), MinSettings(style="quickmin")]


@pytest.mark.parametrize("settings", STYLES, ids=lambda s: f"{s.style}-{s.line}")
def test_min_styles_equal_cpu_without_per_atom_copies(monkeypatch, settings):
    copies = Copies(monkeypatch)
    count_during_iterations(monkeypatch, copies)
    per_eval = []
    orig_ef = Minimizer.energy_force

    def energy_force(self, resetflag):
        before = copies.count
        e = orig_ef(self, resetflag)
        if copies.on:
            per_eval.append(copies.count - before)
        return e
    monkeypatch.setattr(Minimizer, "energy_force", energy_force)
    cpu, gpu = run_both(CRYSTAL.format(cut=2.5, skin=0.05), settings)
    assert_same(cpu, gpu)
    assert gpu[1].builds > 0  # the rebuild check and builds ran inside the counted evaluations
    assert len(per_eval) >= gpu[1].neval > 0
    # every evaluation and every iteration (thermo rows of device sums included): no per-atom copy
    assert copies.count == 0 and not any(per_eval), (copies.count, copies.nbytes, per_eval)


def test_box_relax_iso_equals_cpu_without_per_atom_copies(monkeypatch):
    copies = Copies(monkeypatch)
    count_during_iterations(monkeypatch, copies)
    cpu, gpu = run_both(RELAX.format(cut=2.5, skin=0.3), MinSettings(style="cg"), maxiter=10, ftol=0.0)
    assert_same(cpu, gpu)
    L0 = 2 * (4 / 0.95) ** (1 / 3)
    assert abs(cpu[0].state.box.lengths[0] - L0) > 1e-3  # the box relaxed
    np.testing.assert_allclose(gpu[0].state.box.lo, cpu[0].state.box.lo, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu[0].state.box.hi, cpu[0].state.box.hi, rtol=0, atol=1e-10)
    assert copies.count == 0, (copies.count, copies.nbytes)


def test_reordering_builds_permute_the_vectors(monkeypatch):
    """Every build reorders atoms into cell order (reorder_every 1; cells of a short cutoff,
    atoms crossing cell faces and the periodic boundary): x0, g, h follow the atoms on the
    device and the minimisation still equals the cpu backend's."""
    from mdgpu.backends.cuda.min_vectors import DeviceMinVectors
    orders = []

    def ids(vec):
        return vec.be.ids.copy_to_host()[:vec.be.n].copy()
    orig_begin, orig_end = DeviceMinVectors.begin_rebuild, DeviceMinVectors.end_rebuild

    def begin_rebuild(self):
        orders.append([ids(self)])
        return orig_begin(self)

    def end_rebuild(self):
        orders[-1].append(ids(self))
        return orig_end(self)
    monkeypatch.setattr(DeviceMinVectors, "begin_rebuild", begin_rebuild)
    monkeypatch.setattr(DeviceMinVectors, "end_rebuild", end_rebuild)
    cpu, gpu = run_both(CRYSTAL.format(cut=1.3, skin=0.02), MinSettings(style="cg"), maxiter=10,
                        reorder_every=1)
    assert_same(cpu, gpu)
    assert len(orders) >= 2
    assert any(not np.array_equal(a, b) for a, b in orders), "no build changed the storage order"


def test_wrapped_atoms_shift_x0_on_a_prism(monkeypatch):
    """A prism with atoms crossing its faces between builds: the line search's origin x0 is
    shifted on the device by the periodic image of the wrap (LAMMPS's reset_coords, through the
    tilted edges), and the minimisation equals the cpu backend's."""
    from mdgpu.backends.cuda.min_vectors import DeviceMinVectors
    shifts = []
    orig = DeviceMinVectors.reset_x0

    def reset_x0(self, box):
        before = self.host("x0")
        orig(self, box)
        shifts.append(float(np.abs(self.host("x0") - before).max()))
    monkeypatch.setattr(DeviceMinVectors, "reset_x0", reset_x0)
    text = CRYSTAL.format(cut=2.5, skin=0.02).replace(
        "region box block 0 2 0 2 0 2", "region box prism 0 2 0 2 0 2 0.3 0.2 0.1").replace(
        "0.1 0.1 0.1 2024", "0.15 0.15 0.15 99")
    cpu, gpu = run_both(text, MinSettings(style="cg"), maxiter=12)
    assert gpu[0].state.box.triclinic
    assert_same(cpu, gpu)
    assert max(shifts) > 3.0  # some atom's x0 moved by a box edge (2 lattice lengths, 3.36)
