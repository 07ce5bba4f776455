"""The numba cpu backend against the numpy reference: forces, energy, virial, dynamics."""
import numpy as np
import pytest

from lj_systems import evaluate, fcc, lj_params, make_state, random_gas
from mdgpu.backends import make_backend


def forces(backend_name, st, params, skin=0.3):
    return evaluate(make_backend(backend_name), st, params, skin)


CASES = {
    # name: (box lengths, positions builder, ntypes, params kwargs)
    "fcc_liquid_like": (lambda r: (fcc((4, 4, 4), 1.6796, 0.08, r), [4 * 1.6796] * 3), 1, {}),
    "small_box_below_2rc": (lambda r: (fcc((2, 2, 2), 1.6796, 0.05, r), [2 * 1.6796] * 3), 1, {}),
    "tiny_box_below_rc": (lambda r: (fcc((1, 1, 1), 1.6796, 0.05, r), [1.6796] * 3), 1, {}),
    "non_cubic": (lambda r: (fcc((6, 3, 2), 1.6796, 0.07, r), [6 * 1.6796, 3 * 1.6796, 2 * 1.6796]), 1, {}),
    "gas_two_types_shift": (lambda r: (random_gas(r, 120, 9.0), [9.0] * 3), 2, {"shift": True}),
    "gas_three_types_cuts": (lambda r: (random_gas(r, 150, np.array([8.0, 9.5, 7.0])), [8.0, 9.5, 7.0]), 3,
                             {"per_pair_cut": True, "mix": "arithmetic"}),
    "dense_sixthpower": (lambda r: (fcc((3, 3, 3), 1.55, 0.04, r), [3 * 1.55] * 3), 2, {"mix": "sixthpower"}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_cpu_equals_reference(case):
    rng = np.random.default_rng(abs(hash(case)) % 2**32)
    builder, ntypes, kw = CASES[case]
    x, L = builder(rng)
    L = np.asarray(L, dtype=float)
    x = np.mod(x, L)
    types = rng.integers(1, ntypes + 1, len(x))
    st = make_state(L, x, types, ntypes)
    params = lj_params(ntypes, **kw)
    f_ref, e_ref, w_ref = forces("reference", st, params)
    f_cpu, e_cpu, w_cpu = forces("cpu", st, params)
    scale = np.abs(f_ref).max()
    assert scale > 0.1
    assert np.abs(f_cpu - f_ref).max() <= 1e-12 * scale
    assert e_cpu == pytest.approx(e_ref, rel=1e-12)
    np.testing.assert_allclose(w_cpu, w_ref, rtol=0, atol=1e-12 * np.abs(w_ref).max())


def test_cpu_tracks_reference_over_nve_steps():
    import mdgpu
    from mdgpu.lammps.thermo_output import LammpsThermo
    from mdgpu.simulation import FixNVE, Simulation
    rng = np.random.default_rng(7)
    x = np.mod(fcc((3, 3, 3), 1.6796, 0.05, rng), 3 * 1.6796)
    sims = []
    for name in ("reference", "cpu"):
        st = make_state([3 * 1.6796] * 3, x, np.ones(len(x), dtype=int), 1)
        st.v = np.random.default_rng(3).normal(0, 1.0, x.shape)
        sim = Simulation(st, make_backend(name), pair=lj_params(1, shift=True), reporter=LammpsThermo())
        sim.neighbor.every, sim.neighbor.check = 1, True
        sim.fixes.append(FixNVE("1"))
        sim.thermo_settings.every = 10
        sim.run(60)
        sims.append(sim)
    ref, cpu = sims
    def unwrapped(sim):
        return sim.state.unwrapped()[np.argsort(sim.state.ids)]
    np.testing.assert_allclose(unwrapped(cpu), unwrapped(ref), rtol=0, atol=1e-10)
    np.testing.assert_allclose(cpu.thermo["TotEng"], ref.thermo["TotEng"], rtol=1e-11)
    assert mdgpu.Simulation is Simulation


def test_velocity_verlet_energy_error_is_second_order():
    """Halving dt cuts the total-energy fluctuation about fourfold (shifted LJ, same time span)."""
    from mdgpu.lammps.thermo_output import LammpsThermo
    from mdgpu.simulation import FixNVE, Simulation
    rng = np.random.default_rng(11)
    x = np.mod(fcc((3, 3, 3), 1.6796, 0.03, rng), 3 * 1.6796)
    spread = []
    for dt, steps in ((0.004, 100), (0.002, 200)):
        st = make_state([3 * 1.6796] * 3, x, np.ones(len(x), dtype=int), 1)
        st.v = np.random.default_rng(5).normal(0, 0.7, x.shape)
        sim = Simulation(st, make_backend("cpu"), pair=lj_params(1, shift=True), reporter=LammpsThermo())
        sim.dt = dt
        sim.fixes.append(FixNVE("1"))
        sim.thermo_settings.every = 1
        sim.run(steps)
        spread.append(np.ptp(sim.thermo["TotEng"]))
    assert spread[0] < 1e-3
    assert 2.5 < spread[0] / spread[1] < 6.0, spread
