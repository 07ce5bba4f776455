"""Plain Python helpers bound into cuda device code: a function's global names rebound to
inline device functions (a fix's scalar program and its helpers, the wall and indenter
geometry). Its own module so that the kernel families that use it (groups, reduce, indent,
region_wall) do not import one another for it."""
import types as pytypes

from numba import cuda


def _rebind(fn, env):
    """``fn`` with the global names in ``env`` bound to other objects."""
    g = dict(fn.__globals__)
    g.update(env)
    return pytypes.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)


def with_device_calls(program):
    """``program`` with the plain helpers it names in ``program.device_calls`` (dependency
    order: each may call those before it) bound to inline device functions. On the host the
    helpers are register_jitable; on the device a generic overload would be compiled through a
    GPU context, which compile_ptx (tests without a GPU) does not have, so they are inlined."""
    calls = getattr(program, "device_calls", ())
    if not calls:
        return program
    env = {}
    for helper in calls:
        env[helper.__name__] = cuda.jit(device=True, inline=True)(_rebind(helper, env))
    return _rebind(program, env)
