"""Every cuda-backend kernel compiles to PTX for sm_80 in every precision mode, with the
argument types the backend launches it with (``kernels.signatures``); for sm_90 the pair
kernels of one style and the integrators in double (the Python lowering, which is what costs
minutes here, is the same for every target: only the last NVVM step sees the capability);
and the float32
paths really are float32: no float64 instruction in single mode, no float64 division (the
pair math's 1/r^2) in mixed mode.

compile_ptx needs the real numba.cuda target, so this file skips itself under the simulator
(the simulator tests run in a subprocess of their own: test_cuda_simulator.py).
"""
import os

import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") == "1":
    pytest.skip("compile_ptx is not available under the CUDA simulator", allow_module_level=True)

from numba import cuda  # noqa: E402

from mdgpu.backends.cuda import kernels  # noqa: E402
from mdgpu.backends.cuda.precision import PRECISION  # noqa: E402
from mdgpu.styles import load  # noqa: E402

# Every registered pair style's evaluator through the generic pair kernels.
STYLES = {name: (cls.evaluate, cls.params) for name, cls in sorted(load("pair").items())}
PAIR_KERNELS = kernels.PAIR_KERNELS

CCS = ((8, 0), (9, 0))
# Kernels whose arithmetic depends on the precision mode (the rest are integer-only).
FLOAT_KERNELS = ("wrap_and_index", "wrap_and_index_tri", "flip_atoms_tri", "flip_atoms_dev", "build_full_list", "closest_pair", *[f"{k}@{s}" for k in PAIR_KERNELS for s in STYLES],
                 "initial_integrate", "final_integrate", "save_positions", "kinetic_terms",
                 "sum_rows", "gather_atoms", "scatter_back")

_PTX = {}


def funcs(mode, style):
    return kernels.pyfuncs(PRECISION[mode], STYLES[style] if style else None)


def ptx_of(mode, name, sig, cc):
    """name: a kernel, or pair_kernel@style."""
    name, _, style = name.partition("@")
    fn = funcs(mode, style)[name]
    key = (id(fn), str(sig), cc)
    if key not in _PTX:
        _PTX[key] = cuda.compile_ptx(fn, sig, cc=cc)[0]
    return _PTX[key]


def all_cases():
    for mode in PRECISION:
        sigs = kernels.signatures(PRECISION[mode])
        for name, siglist in sigs.items():
            for style in (STYLES if name in PAIR_KERNELS else [""]):
                for sig in siglist:
                    yield mode, f"{name}@{style}" if style else name, sig


def test_every_kernel_has_a_signature():
    for mode in PRECISION:
        assert set(kernels.signatures(PRECISION[mode])) == set(funcs(mode, next(iter(STYLES))))
        assert set(kernels.signatures(PRECISION[mode], pair=False)) == set(funcs(mode, ""))


# sm_90: a subset (see the module docstring)
SM90_KERNELS = ("initial_integrate", "final_integrate", "wrap_and_index", "build_full_list", *PAIR_KERNELS)


@pytest.mark.parametrize("cc,only_mode", [(CCS[0], m) for m in PRECISION] + [(CCS[1], "double")],
                         ids=lambda v: f"sm_{v[0]}{v[1]}" if isinstance(v, tuple) else v)
def test_all_kernels_compile(cc, only_mode):
    seen = set()
    first_style = next(iter(STYLES))
    for mode, name, sig in all_cases():
        base, _, style = name.partition("@")
        if mode != only_mode:
            continue
        if cc != CCS[0] and (base not in SM90_KERNELS or (style and style != first_style)):
            continue
        fn = funcs(mode, style)[base]
        if mode != "double" and fn is funcs("double", style)[base]:
            continue  # the integer kernels are one function for every mode: the double case has them
        if (id(fn), str(sig)) in seen:
            continue
        seen.add((id(fn), str(sig)))
        ptx = ptx_of(mode, name, sig, cc)
        assert f".target sm_{cc[0]}{cc[1]}" in ptx, name
        assert ".entry" in ptx, name


@pytest.mark.parametrize("name", FLOAT_KERNELS)
def test_single_mode_has_no_float64(name):
    for sig in kernels.signatures(PRECISION["single"])[name.partition("@")[0]]:
        ptx = ptx_of("single", name, sig, CCS[0])
        body = ptx.split(".entry", 1)[1]
        lines = [ln for ln in body.splitlines() if ".f64" in ln and not _libdevice_trig(ln)]
        assert not lines, f"{name}: float64 instruction in a single-precision kernel: {lines[:3]}"


def _libdevice_trig(line):
    """libdevice's sinf/cosf (pair_style soft) reduce huge arguments through one float64
    product with 2^-64 pi/2 (0d3BF921FB54442D19); that slow path is not our arithmetic."""
    return (".reg .f64" in line or "cvt.rn.f64.s64" in line or "cvt.rn.f32.f64" in line
            or ("mul.f64" in line and "0d3BF921FB54442D19" in line))


@pytest.mark.parametrize("name", [f"{k}@{s}" for k in PAIR_KERNELS for s in STYLES])
def test_mixed_mode_pair_math_is_float32(name):
    sig = kernels.signatures(PRECISION["mixed"])[name.partition("@")[0]][0]
    ptx = ptx_of("mixed", name, sig, CCS[0])
    assert "div.rn.f64" not in ptx and "rcp.rn.f64" not in ptx, name
    assert "div.rn.f32" in ptx or "rcp.rn.f32" in ptx, name
    # Separations are formed in float64 and rounded once to float32 (cvt.rn.f32.f64).
    assert "cvt.rn.f32.f64" in ptx, name
    dsig = kernels.signatures(PRECISION["double"])[name.partition("@")[0]][0]
    dptx = ptx_of("double", name, dsig, CCS[0])
    assert "div.rn.f64" in dptx or "rcp.rn.f64" in dptx, name


def test_fix_scalar_programs_compile():
    """Every scalar program a registered fix runs compiles as the one-thread device kernel."""
    from numba import float64, types

    from mdgpu import styles
    from mdgpu.backends.cuda.groups import program_kernel
    programs = {p for cls in styles.load("fix").values() for p in cls.programs}
    assert len(programs) >= 5
    sig = (types.Array(float64, 1, "C"), float64, float64)
    # numba-cuda compiles a device function a program calls (fix/nh.py's helpers) for the
    # current device's compute capability: without a GPU, the capability asked for here
    import types as pytypes
    from unittest import mock
    import numba.cuda.dispatcher as dispatcher
    device = pytypes.SimpleNamespace(compute_capability=CCS[0])
    with mock.patch.object(dispatcher, "get_current_device", lambda: device):
        for p in programs:
            ptx = cuda.compile_ptx(program_kernel(p), sig, cc=CCS[0])[0]
            assert ".entry" in ptx, p.__name__


def test_reduce_program_kernels_compile():
    """fix nvt's folded step: the one-block sum + chain half step (reduce.reduce_program_kernel
    of nvt_half_step) and the two integrate passes it pairs with, in every precision mode."""
    from numba import float64, int64, types

    from mdgpu import styles
    from mdgpu.backends.cuda.reduce import reduce_program_kernel
    from mdgpu.fix.nvt import nvt_half_step
    programs = {p for cls in styles.load("fix").values() for p in cls.programs}
    assert nvt_half_step in programs
    sig = (types.Array(float64, 2, "C"), int64, types.Array(float64, 1, "C"), int64, float64, float64)
    for mode in PRECISION:
        for name in ("scaled_initial_integrate", "final_integrate_mvv"):
            for s in kernels.signatures(PRECISION[mode])[name]:
                assert ".entry" in ptx_of(mode, name, s, CCS[0]), (mode, name)
    ptx = cuda.compile_ptx(reduce_program_kernel(nvt_half_step), sig, cc=CCS[0])[0]
    assert ".entry" in ptx and "bar.sync" in ptx
