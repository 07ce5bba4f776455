"""``variable`` styles and a safe evaluator for equal- and vector-style formulas.

The evaluator is a small recursive-descent parser (no Python ``eval``): numbers, + - * / ^ %,
comparisons, && || !, parentheses, math functions, group functions, special functions of
global vectors (sum min max ave trap slope), references ``c_ID``, ``c_ID[i]``, ``f_ID``,
``f_ID[i]``, ``f_ID[i][j]``, ``v_name``, ``v_name[i]`` and thermo keywords.
Precedence follows LAMMPS: unary - and ! bind tightest, then ^, then * / %, then + -.

A value is a float, or a numpy array in a vector-style formula (operations act element by
element, as LAMMPS's vector-style variables). Computes, fixes and groups are read from
``Variables.sim`` (the Simulation the script drives); group functions reduce through the
backend's group primitives (one small read-back: they run on output steps only), and bound()
and gyration() copy the state to the host first.
"""
from __future__ import annotations

import math
import os
import re
import time

import numpy as np

from .. import parse
from ..errors import MdgpuError
from . import atom_vars
from .atom_vars import ATOM_VECTORS, MASK_FUNCS

NAME_RE = re.compile(r"^[A-Za-z0-9_]+$")
FUNCS1 = {"sqrt": math.sqrt, "exp": math.exp, "ln": math.log, "log": math.log10, "abs": abs,
          "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
          "atan": math.atan, "ceil": math.ceil, "floor": math.floor, "round": round,
          "sign": lambda x: 1.0 if x >= 0.0 else -1.0}
FUNCS2 = {"atan2": math.atan2, "fmod": math.fmod}
NUMPY1 = {"sqrt": np.sqrt, "exp": np.exp, "ln": np.log, "log": np.log10, "abs": np.abs,
          "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos,
          "atan": np.arctan, "ceil": np.ceil, "floor": np.floor, "round": np.rint,
          "sign": lambda x: np.where(x >= 0.0, 1.0, -1.0)}
CONSTANTS = {"PI": math.pi, "version": 20250722.0, "on": 1.0, "off": 0.0, "true": 1.0,
             "false": 0.0, "yes": 1.0, "no": 0.0}
GROUP_FUNCS = ("count", "mass", "charge", "xcm", "vcm", "fcm", "bound", "gyration", "ke",
               "angmom", "torque", "inertia", "omega")
SPECIAL_FUNCS = ("sum", "min", "max", "ave", "trap", "slope")
# LAMMPS's BIG: what slope() returns for fewer than two points and bound() of an empty group.
BIG = 1.0e20
MAXBIGINT = float(2 ** 63)  # stride() past its last step: LAMMPS's largest step, as a double
TOKEN_RE = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|([A-Za-z_][A-Za-z0-9_]*(?:\[[^\]\[]*\])*)"
                      r"|(\*\*|==|!=|<=|>=|&&|\|\||\|\^|[-+*/^%()<>!,\[\]]))")
REF_RE = re.compile(r"^([cfv])_([A-Za-z0-9_]+)((?:\[[^\]]*\])*)$")
WORD_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[[^\]]*\])*)$")
DIMS = {"x": 0, "y": 1, "z": 2}
_T0 = time.perf_counter()


def _fmt(value: float) -> str:
    return f"{value:.15g}"


def _indices(text, allowed):
    """The integers of ``[i]`` / ``[i][j]`` (LAMMPS: positive)."""
    out = []
    for part in re.findall(r"\[([^\]]*)\]", text):
        try:
            k = int(part)
        except ValueError:
            raise MdgpuError(f"Invalid index [{part}] in variable formula") from None
        if k <= 0:
            raise MdgpuError("Index between variable brackets must be positive")
        out.append(k)
    if len(out) > allowed:
        raise MdgpuError(f"Invalid reference {text} in variable formula")
    return out


class LoopValues:
    """The values of a loop variable, lo..hi zero-padded to ``width``, made on demand: ``next``
    drops the first one in O(1) (a list copied per pass made N-pass loops quadratic) and a loop
    of 1e9 holds no list of 1e9 strings."""

    __slots__ = ("lo", "hi", "width")

    def __init__(self, lo: int, hi: int, width: int = 0):
        self.lo, self.hi, self.width = lo, hi, width

    def __len__(self):
        return max(0, self.hi - self.lo + 1)

    def __getitem__(self, k):
        if isinstance(k, slice):
            start, stop, step = k.indices(len(self))
            if step != 1:
                return [self[j] for j in range(start, stop, step)]
            return LoopValues(self.lo + start, self.lo + max(start, stop) - 1, self.width)
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(k)
        return str(self.lo + k).zfill(self.width)

    def __eq__(self, other):
        return list(self) == list(other)

class Evaluator:
    """One formula. ``resolve(name)`` gives references and thermo keywords; ``call(name,
    raw_args)`` the group and special functions (their arguments are IDs, not numbers)."""

    def __init__(self, text: str, resolve, call=None, vector=False):
        self.text = text
        self.resolve = resolve
        self.call = call
        self.vector = vector
        self.tokens = self._tokenize(text)
        self.pos = 0

    def _tokenize(self, text):
        tokens = []
        k = 0
        text = text.rstrip()
        while k < len(text):
            m = TOKEN_RE.match(text, k)
            if not m or m.end() == k:
                raise MdgpuError(f"invalid syntax in variable formula {self.text!r} at {text[k:].strip()!r}")
            num, name, op = m.groups()
            tokens.append(("num", float(num)) if num else ("name", name) if name else ("op", op))
            k = m.end()
        return tokens

    def _peek(self):
        return self.tokens[self.pos] if self.pos < len(self.tokens) else (None, None)

    def _take(self, op=None):
        tok = self._peek()
        if op is not None and tok != ("op", op):
            raise MdgpuError(f"invalid syntax in variable formula {self.text!r}: expected {op!r}")
        self.pos += 1
        return tok

    def parse(self):
        if not self.tokens:
            raise MdgpuError("empty variable formula")
        v = self._or()
        if self.pos != len(self.tokens):
            raise MdgpuError(f"invalid syntax in variable formula {self.text!r}")
        return v

    def _binary(self, ops, sub, apply):
        v = sub()
        while self._peek()[0] == "op" and self._peek()[1] in ops:
            op = self._take()[1]
            v = apply(op, v, sub())
        return v

    @staticmethod
    def _logic(fn):
        def apply(o, a, b):
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                return fn(np.asarray(a) != 0.0, np.asarray(b) != 0.0).astype(float)
            return float(fn(bool(a), bool(b)))
        return apply

    def _or(self):
        return self._binary(("||", "|^"), self._and,
                            lambda o, a, b: self._logic(np.logical_or if o == "||" else np.logical_xor)(o, a, b))

    def _and(self):
        return self._binary(("&&",), self._eq, self._logic(np.logical_and))

    @staticmethod
    def _compare(fn):
        def apply(o, a, b):
            r = fn(a, b)
            return r.astype(float) if isinstance(r, np.ndarray) else float(r)
        return apply

    def _eq(self):
        ops = {"==": lambda a, b: a == b, "!=": lambda a, b: a != b}
        return self._binary(tuple(ops), self._cmp, lambda o, a, b: self._compare(ops[o])(o, a, b))

    def _cmp(self):
        ops = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}
        return self._binary(tuple(ops), self._add, lambda o, a, b: self._compare(ops[o])(o, a, b))

    def _add(self):
        return self._binary(("+", "-"), self._mul, lambda o, a, b: a + b if o == "+" else a - b)

    def _mul(self):
        def apply(o, a, b):
            if o == "*":
                return a * b
            if np.any(np.asarray(b) == 0.0):
                raise MdgpuError(f"divide by 0 in variable formula {self.text!r}")
            return a / b if o == "/" else np.fmod(a, b) if isinstance(a, np.ndarray) or isinstance(b, np.ndarray) \
                else math.fmod(a, b)
        return self._binary(("*", "/", "%"), self._pow, apply)

    def _pow(self):
        v = self._unary()
        while self._peek() in (("op", "^"), ("op", "**")):
            self._take()
            b = self._unary()
            if isinstance(v, np.ndarray) or isinstance(b, np.ndarray):
                v = np.power(v, b)
                continue
            try:
                v = math.pow(v, b)
            except (OverflowError, ValueError):
                raise MdgpuError(f"invalid power {v}^{b} in variable formula {self.text!r}") from None
        return v

    def _unary(self):
        tok = self._peek()
        if tok == ("op", "-"):
            self._take()
            return -self._unary()
        if tok == ("op", "+"):
            self._take()
            return self._unary()
        if tok == ("op", "!"):
            self._take()
            v = self._unary()
            return (np.asarray(v) == 0.0).astype(float) if isinstance(v, np.ndarray) else float(not v)
        return self._atom()

    def _atom(self):
        kind, val = self._take()
        if kind == "num":
            return val
        if kind == "op" and val == "(":
            v = self._or()
            self._take(")")
            return v
        if kind == "op" and val == "[":  # a vector literal [1,2,3] (vector-style variables)
            items = [self._or()]
            while self._peek() == ("op", ","):
                self._take()
                items.append(self._or())
            self._take("]")
            return np.array([float(x) for x in items])
        if kind == "name":
            if self._peek() == ("op", "("):
                self._take("(")
                if val in GROUP_FUNCS or val in SPECIAL_FUNCS or val in MASK_FUNCS:
                    return self.call(val, self._raw_args())
                args = [self._or()]
                while self._peek() == ("op", ","):
                    self._take()
                    args.append(self._or())
                self._take(")")
                return self._math(val, args)
            if val in CONSTANTS:
                return CONSTANTS[val]
            return self.resolve(val)
        raise MdgpuError(f"invalid syntax in variable formula {self.text!r}")

    def _raw_args(self):
        """The words between the parentheses of a group or special function."""
        args, cur = [], []
        while True:
            kind, val = self._take()
            if kind is None:
                raise MdgpuError(f"invalid syntax in variable formula {self.text!r}: expected ')'")
            if (kind, val) in (("op", ","), ("op", ")")):
                args.append("".join(str(int(c)) if isinstance(c, float) else c for c in cur))
                cur = []
                if val == ")":
                    return args
                continue
            cur.append(val)

    def _math(self, name, args):
        step_fn = STEP_FUNCS.get(name)
        if step_fn is not None:
            fn, arity = step_fn
            return fn(self, *args) if len(args) == arity else self._bad(name, args)
        if name == "ternary" and len(args) == 3:
            if isinstance(args[0], np.ndarray):
                return np.where(args[0] != 0.0, args[1], args[2])
            return args[1] if args[0] != 0.0 else args[2]
        vec = any(isinstance(a, np.ndarray) for a in args)
        try:
            if name in FUNCS1 and len(args) == 1:
                return NUMPY1[name](args[0]) if vec else float(FUNCS1[name](args[0]))
            if name in FUNCS2 and len(args) == 2:
                return (np.arctan2 if name == "atan2" else np.fmod)(*args) if vec else float(FUNCS2[name](*args))
        except (ValueError, OverflowError):
            raise MdgpuError(f"invalid argument to {name}() in variable formula {self.text!r}") from None
        return self._bad(name, args)

    def _bad(self, name, args):
        raise MdgpuError(f"unknown function {name}() with {len(args)} argument(s) in variable formula {self.text!r}")

    # --- functions of the timestep (LAMMPS's ramp, stagger, logfreq, stride, ...) ----------
    def _sim(self):
        sim = getattr(getattr(self.resolve, "__self__", None), "sim", None)
        if sim is None:
            raise MdgpuError(f"variable formula {self.text!r} needs a simulation")
        return sim

    def _ramp(self, x, y):
        sim = self._sim()
        if not getattr(sim, "running", False):
            raise MdgpuError("Cannot use ramp in variable formula between runs")
        delta = float(sim.step - sim.begin_step)
        if delta != 0.0:
            delta /= sim.end_step - sim.begin_step
        return x + delta * (y - x)

    def _vdisplace(self, x, y):
        sim = self._sim()
        if not getattr(sim, "running", False):
            raise MdgpuError("Cannot use vdisplace in variable formula between runs")
        return x + y * (sim.step - sim.begin_step) * sim.dt

    def _wiggle(self, x, y, z, cosine):
        sim = self._sim()
        if not getattr(sim, "running", False):
            raise MdgpuError(f"Cannot use {'cwiggle' if cosine else 'swiggle'} in variable formula between runs")
        if z <= 0.0:
            raise MdgpuError(f"Invalid {'cwiggle' if cosine else 'swiggle'}(x,y,z) function in variable "
                             "formula: z must be > 0")
        arg = 2.0 * math.pi * (sim.step - sim.begin_step) * sim.dt / z
        return x + y * (1.0 - math.cos(arg)) if cosine else x + y * math.sin(arg)

    def _stagger(self, x, y):
        step = self._sim().step
        ix, iy = int(x), int(y)
        if ix <= 0 or iy <= 0 or iy >= ix:
            raise MdgpuError("Invalid math function in variable formula")
        lower = step // ix * ix
        return float(lower + iy if step - lower < iy else lower + ix)

    def _logfreq(self, x, y, z, mode=1):
        step = self._sim().step
        ix, iy, iz = int(x), int(y), int(z)
        if ix <= 0 or iy <= 0 or iz <= 0 or (mode == 1 and iy >= iz):
            raise MdgpuError("Invalid math function in variable formula")
        if step < ix:
            return float(ix)
        lower = ix
        while step >= iz * lower:
            lower *= iz
        if mode == 1:
            multiple = step // lower
            return float((multiple + 1) * lower if multiple < iy else lower * iz)
        # logfreq2: y points spread evenly over each decade [lower, z lower], rounded up
        delta = (iz - 1) * lower / iy
        return float(min(math.ceil(lower + ((step - lower) // delta + 1) * delta), iz * lower))

    def _random(self, x, y, z, normal=False):
        """LAMMPS's random(lo,hi,seed) and normal(mu,sigma,seed): one RanMars per script,
        seeded by the first call of either."""
        owner = self.resolve.__self__
        if owner._ranmars is None:
            seed = int(z)
            if seed <= 0:
                raise MdgpuError("Invalid math function in variable formula")
            from ..random_mars import RanMars
            owner._ranmars, owner._gauss_saved = RanMars(seed), None
        rng = owner._ranmars
        if not normal:
            return rng.uniform(1)[0] * (y - x) + x
        if owner._gauss_saved is not None:  # polar Box-Muller: the second value of a pair
            g, owner._gauss_saved = owner._gauss_saved, None
            return x + y * g
        while True:
            v1, v2 = 2.0 * rng.uniform(1)[0] - 1.0, 2.0 * rng.uniform(1)[0] - 1.0
            rsq = v1 * v1 + v2 * v2
            if 0.0 < rsq < 1.0:
                break
        fac = math.sqrt(-2.0 * math.log(rsq) / rsq)
        owner._gauss_saved = v1 * fac
        return x + y * v2 * fac

    def _stride(self, x, y, z):
        step = self._sim().step
        ix, iy, iz = int(x), int(y), int(z)
        if ix < 0 or iy < 0 or iz <= 0 or ix > iy:
            raise MdgpuError("Invalid math function in variable formula")
        if step < ix:
            return float(ix)
        nxt = ix + ((step - ix) // iz + 1) * iz
        return float(nxt) if nxt <= iy else MAXBIGINT


STEP_FUNCS = {  # name: (method, number of arguments)
    "ramp": (Evaluator._ramp, 2), "vdisplace": (Evaluator._vdisplace, 2),
    "swiggle": (lambda self, x, y, z: self._wiggle(x, y, z, False), 3),
    "cwiggle": (lambda self, x, y, z: self._wiggle(x, y, z, True), 3),
    "stagger": (Evaluator._stagger, 2), "logfreq": (Evaluator._logfreq, 3),
    "logfreq2": (lambda self, x, y, z: self._logfreq(x, y, z, 2), 3),
    "stride": (Evaluator._stride, 3),
    "random": (Evaluator._random, 3),
    "normal": (lambda self, x, y, z: self._random(x, y, z, True), 3),
}


class Variables:
    """Named variables; ``thermo(name)`` resolves thermo keywords in formulas and ``sim``
    (set by the script runner) gives computes, fixes and groups."""

    STRING_STYLES = ("index", "loop", "string", "getenv", "format", "file", "internal", "timer")

    def __init__(self, thermo=None):
        self.vars: dict[str, tuple[str, list[str]]] = {}
        self.thermo = thermo
        self.sim = None
        self._depth = 0
        self._names = []  # variables being evaluated, innermost last (LAMMPS's "Variable NAME:")
        self._modes = []  # the style of each formula being evaluated: equal | vector | atom
        self._ranmars = None  # random() and normal() draw from one RanMars, as LAMMPS's

    # --- definition ------------------------------------------------------------------------
    def define(self, name: str, style: str, args: list[str], from_command_line: bool = False) -> None:
        if not NAME_RE.match(name):
            raise MdgpuError(f"variable name {name!r} must be alphanumeric or underscore characters")
        if style == "delete":
            parse.nargs([name, style, *args], 2, "variable delete")
            self.vars.pop(name, None)
            return
        if style == "index":
            if not args:
                raise MdgpuError("variable index needs at least one value")
            if name in self.vars:
                return  # LAMMPS keeps an existing index variable (e.g. from -var)
            self.vars[name] = ("index", list(args))
        elif style == "string":
            if len(args) != 1:
                raise MdgpuError("variable string needs exactly one value (quote text with spaces)")
            self._same_style(name, "string")
            self.vars[name] = ("string", list(args))
        elif style in ("equal", "vector", "atom"):
            if not args:
                raise MdgpuError(f"variable {style} needs a formula")
            self._same_style(name, style)
            self.vars[name] = (style, [" ".join(args)])
        elif style == "loop":
            if name in self.vars:
                return  # as index: an existing loop variable is kept
            pad = bool(args) and args[-1] == "pad"
            nums = args[:-1] if pad else args
            if len(nums) not in (1, 2):
                raise MdgpuError("variable loop needs N or N1 N2 [pad]")
            bounds = [parse.integer(w) for w in nums]  # LAMMPS's inumeric: 1_0, 1e3 refused
            lo, hi = (1, bounds[0]) if len(bounds) == 1 else bounds
            if lo < 0 or hi < lo:
                raise MdgpuError(f"invalid variable loop range {lo} {hi}")
            width = len(str(hi)) if pad else 0
            self.vars[name] = ("loop", LoopValues(lo, hi, width))
        elif style == "internal":
            if len(args) != 1:
                raise MdgpuError("Illegal variable internal command: expected 1 argument")
            try:
                float(args[0])
            except ValueError:
                raise MdgpuError(f"Expected floating point parameter instead of '{args[0]}' in input "
                                 "script or data file") from None
            self._same_style(name, "internal")
            self.vars[name] = ("internal", [args[0]])
        elif style == "getenv":
            if len(args) != 1:
                raise MdgpuError("Illegal variable getenv command: expected 1 argument")
            if name in self.vars:
                return  # LAMMPS keeps an existing getenv variable, as index
            self.vars[name] = ("getenv", [args[0]])
        elif style == "format":
            if len(args) != 2:
                raise MdgpuError("Illegal variable format command: expected 2 arguments")
            if not re.fullmatch(r"%[-+ #0]*\d*(\.\d+)?[efgEFG]", args[1]):
                raise MdgpuError(f"Incorrect conversion in format string {args[1]}")
            self._same_style(name, "format")
            self.vars[name] = ("format", list(args))
        elif style == "file":
            if len(args) != 1:
                raise MdgpuError("Illegal variable file command: expected 1 argument")
            if name in self.vars:
                return  # as index
            try:
                with open(args[0]) as fh:
                    lines = [ln.split("#", 1)[0].strip() for ln in fh]
            except OSError as exc:
                raise MdgpuError(f"Cannot open file variable file {args[0]}: {exc.strerror}") from None
            values = [ln for ln in lines if ln]
            if not values:
                raise MdgpuError(f"File variable {name} could not read value")
            self.vars[name] = ("file", values)
        elif style == "timer":
            if args:
                raise MdgpuError("Illegal variable timer command: expected no arguments")
            self._same_style(name, "timer")
            self.vars[name] = ("timer", [_fmt(time.perf_counter() - _T0)])
        elif style == "atomfile":
            if len(args) != 1:
                raise MdgpuError("Illegal variable atomfile command: expected 1 argument")
            # LAMMPS reads atomfile values by atom ID through the atom map, which atom_style
            # atomic has only after atom_modify map (not modelled by mdgpu)
            raise MdgpuError("Cannot use atomfile-style variable unless an atom map exists")
        elif style in ("world", "universe", "uloop", "python"):
            raise MdgpuError(f"variable style {style} is not supported by mdgpu")
        else:
            raise MdgpuError(f"unknown variable style {style}")

    def _same_style(self, name, style):
        if name in self.vars and self.vars[name][0] != style:
            raise MdgpuError(f"cannot redefine variable {name} as a different style")

    def next(self, name: str) -> bool:
        """Advance an index, loop or file variable; False (and the variable removed) when exhausted."""
        if name not in self.vars:
            raise MdgpuError(f"invalid variable {name} in next command")
        style, vals = self.vars[name]
        if style not in ("index", "loop", "file"):
            raise MdgpuError(f"invalid variable style {style} with next command (index or loop only)")
        if len(vals) <= 1:
            del self.vars[name]
            return False
        self.vars[name] = (style, vals[1:])
        return True

    # --- queries for fixes (they see this object as sim.variables, never import it) -------
    def exists(self, name: str) -> bool:
        return name in self.vars

    def style(self, name: str) -> str | None:
        return self.vars[name][0] if name in self.vars else None

    def is_equal_style(self, name: str) -> bool:
        """LAMMPS's equalstyle(): equal, internal, timer (numbers, not strings)."""
        return self.style(name) in ("equal", "internal", "timer")

    def equal(self, name: str) -> float:
        """Value of an equal-style variable (LAMMPS's compute_equal)."""
        return float(self._value_of(name, indexed=None))

    def vector(self, name: str) -> np.ndarray:
        style, vals = self.vars[name]
        return np.atleast_1d(self._evaluate(vals[0], name, mode="vector")).astype(float)

    def is_atom_style(self, name: str) -> bool:
        """LAMMPS's atomstyle(): atom (and atomfile) variables give one value per atom."""
        return self.style(name) in ("atom", "atomfile")

    def evaluate_atom(self, name: str) -> np.ndarray:
        """Atom-style variable ``name``: one float64 per atom, in storage order."""
        if not self.is_atom_style(name):
            raise MdgpuError(f"Variable {name} is not an atom-style variable")
        self._need_sim()
        return atom_vars.per_atom(self.sim, self._evaluate(self.vars[name][1][0], name, mode="atom"))

    def demand(self, name: str):
        """What evaluating ``name`` needs from the step's force evaluation (its computes'
        demands; energy and virial where it names thermo keywords that need them)."""
        from .thermo_output import ENERGY_KEYWORDS, VIRIAL_KEYWORDS
        return atom_vars.formula_demand(self, name, ENERGY_KEYWORDS, VIRIAL_KEYWORDS)

    def substitute(self, text: str) -> str:
        """``$x``, ``${name}`` and ``$(expr)`` replaced in ``text`` (fix print's string)."""
        from .reader import substitute
        return substitute(text, self.text, self.evaluate_formula)

    # --- values -----------------------------------------------------------------------------
    def text(self, name: str) -> str:
        """Value as substituted by ``$name``: equal-style variables are evaluated."""
        if name not in self.vars:
            raise MdgpuError(f"substitution for illegal variable {name}")
        style, vals = self.vars[name]
        if style == "equal":
            return _fmt(self._evaluate(vals[0], name))
        if style == "vector":
            v = self.vector(name)
            return "[" + ",".join(_fmt(x) for x in v) + "]"
        if style == "getenv":
            return os.environ.get(vals[0], "")
        if style == "format":
            return vals[1] % self.equal(vals[0]) if vals[0] in self.vars else self._fail_format(vals[0])
        if style in ("atom", "atomfile"):  # one value per atom: no string (LAMMPS's retrieve)
            raise MdgpuError(f"Substitution for illegal variable {name}")
        return vals[0]

    def _fail_format(self, vname):
        raise MdgpuError(f"Variable {vname} for format is not an equal-style variable")

    def evaluate_formula(self, formula: str) -> float:
        return self._evaluate(formula, None)

    def _evaluate(self, formula, name, mode="equal"):
        if name is not None and name in self._names:
            # LAMMPS's eval_in_progress: a variable that needs its own value
            raise MdgpuError(f"Variable {name}: has a circular dependency")
        self._depth += 1
        self._names.append(name)
        self._modes.append(mode)
        try:
            if self._depth > 50:
                raise MdgpuError("variable formulas refer to each other in a loop")
            v = Evaluator(formula, self._resolve, self._call, mode == "vector").parse()
            if isinstance(v, np.ndarray) and mode == "equal":
                raise self._error("Vector-style variable in equal-style variable formula")
            return v
        finally:
            self._depth -= 1
            self._names.pop()
            self._modes.pop()

    def _error(self, msg):
        """LAMMPS's error of the innermost named variable being evaluated."""
        name = next((n for n in reversed(self._names) if n is not None), None)
        return MdgpuError(f"Variable {name}: {msg}" if name else msg)

    @property
    def _mode(self):
        return self._modes[-1] if self._modes else "equal"

    def _value_of(self, vname, indexed):
        # LAMMPS names the referenced variable in these errors, not the one being evaluated.
        style, vals = self.vars[vname]
        if style == "equal":
            if indexed:
                raise MdgpuError(f"Variable {vname}: Invalid index into variable {vname} in variable formula")
            return self._evaluate(vals[0], vname)
        if style in ("atom", "atomfile"):
            if indexed:  # v_name[ID]: one atom's value, found through the atom map
                raise MdgpuError("Indexed per-atom vector in variable formula without atom map")
            if self._mode != "atom":
                raise MdgpuError(f"Variable {vname}: Atom-style variable in {self._mode}-style variable formula")
            return self.evaluate_atom(vname)
        if style == "vector":
            if not indexed and self._mode == "atom":
                raise self._error("Vector-style variable in atom-style variable formula")
            if not indexed and self._mode == "vector":
                return self.vector(vname)  # a vector in a vector-style formula
            if not indexed:
                raise MdgpuError(f"Variable {vname}: Vector-style variable in equal-style variable formula")
            v = self.vector(vname)
            if indexed[0] > len(v):
                raise MdgpuError(f"Variable {vname}: Invalid index into vector-style variable")
            return float(v[indexed[0] - 1])
        if style == "timer" or style == "internal":
            return float(vals[0])
        text = self.text(vname)
        try:
            return float(text)
        except ValueError:
            raise MdgpuError(f"Variable {vname}: Non-numeric variable value in variable formula") from None

    def _resolve(self, name: str):
        m = REF_RE.match(name)
        if m and m.group(1) == "v":
            vname = m.group(2)
            if vname not in self.vars:
                raise MdgpuError(f"invalid variable name {name} in variable formula")
            return self._value_of(vname, _indices(m.group(3), 1))
        if m and m.group(1) in "cf":
            return self._reference(m.group(1), m.group(2), _indices(m.group(3), 2))
        w = WORD_RE.match(name)
        if w and w.group(1) in ATOM_VECTORS:
            sim = self._need_sim()
            if w.group(2):  # x[ID]: one atom's value, found through the atom map
                _indices(w.group(2), 1)
                raise MdgpuError("Indexed per-atom vector in variable formula without atom map")
            return atom_vars.atom_vector(sim, name, self._mode, self._error)
        if w and re.match(r"^[id]2?_", name):  # fix property/atom values
            return atom_vars.custom_vector(self._need_sim(), w.group(1), w.group(2), self._mode, self._error)
        if self.thermo is not None:
            return self.thermo(name)
        raise MdgpuError(f"invalid thermo keyword {name!r} in variable formula")

    def _need_sim(self):
        if self.sim is None or self.sim.state is None:
            raise self._error("Variable formula references computes, fixes or groups before the box is defined")
        from .commands.computes import thermo_computes
        thermo_computes(self.sim)  # LAMMPS's thermo_temp/press/pe exist from the box on
        return self.sim

    # --- computes and fixes -------------------------------------------------------------------
    def _reference(self, kind, rid, idx):
        sim = self._need_sim()
        if kind == "c":
            comp = getattr(sim, "computes", {}).get(rid)
            if comp is None:
                raise self._error(f"Invalid compute ID '{rid}' in variable formula")
            if not idx:
                if comp.scalar_flag:
                    return float(comp.scalar(sim))
                if comp.peratom_flag and not comp.size_peratom_cols and self._mode == "atom":
                    return atom_vars.peratom_source(comp, sim, 0, "compute", self._mode, self._error)
                raise self._error("Mismatched compute in variable formula")
            if len(idx) == 1 and comp.vector_flag:
                vec = comp.vector(sim)
                if idx[0] > len(vec):
                    raise self._error("Variable formula compute vector is accessed out-of-range")
                return float(vec[idx[0] - 1])
            if len(idx) == 1 and comp.peratom_flag and comp.size_peratom_cols and self._mode == "atom":
                return atom_vars.peratom_source(comp, sim, idx[0], "compute", self._mode, self._error)
            raise self._error("Mismatched compute in variable formula")
        fix = self._find_fix(rid)
        peratom = getattr(fix, "peratom_flag", False)
        cols = getattr(fix, "size_peratom_cols", 0)
        if peratom and not getattr(fix, "scalar_flag", False) and not getattr(fix, "vector_flag", False):
            # LAMMPS reads a fix's per-atom values in a run only on multiples of peratom_freq
            freq = getattr(fix, "peratom_freq", 1) or 1
            if getattr(sim, "running", False) and sim.step % freq:
                raise self._error("Fix in variable not computed at a compatible time")
            if self._mode == "atom" and (not idx and not cols or len(idx) == 1 and cols):
                return atom_vars.peratom_source(fix, sim, idx[0] if idx else 0, "fix", self._mode, self._error)
            raise self._error("Mismatched fix in variable formula")
        self._fix_time_check(fix)
        if not idx:
            if getattr(fix, "scalar_flag", False):
                return float(fix.compute_scalar())
            raise self._error("Mismatched fix in variable formula")
        if len(idx) == 1 and getattr(fix, "vector_flag", False):
            if idx[0] > fix.size_vector and not getattr(fix, "size_vector_variable", False):
                raise self._error("Variable formula fix vector is accessed out-of-range")
            return float(fix.compute_vector(idx[0] - 1))
        if len(idx) == 2 and getattr(fix, "array_flag", False):
            if idx[0] > fix.size_array_rows:
                raise self._error("Variable formula fix array is accessed out-of-range")
            if idx[1] > fix.size_array_cols:
                raise self._error("Variable formula fix array is accessed out-of-range")
            return float(fix.compute_array(idx[0] - 1, idx[1] - 1))
        raise self._error("Mismatched fix in variable formula")

    def _find_fix(self, rid):
        for f in self.sim.fixes:
            if f.id == rid:
                return f
        raise self._error(f"Invalid fix ID '{rid}' in variable formula")

    def _fix_time_check(self, fix):
        """LAMMPS reads a fix's global values in a run only on multiples of its global_freq."""
        sim = self.sim
        freq = getattr(fix, "global_freq", 1) or 1
        if getattr(sim, "running", False) and sim.step % freq:
            raise self._error("Fix in variable not computed at a compatible time")

    def _series(self, arg):
        """The values a special function reduces: a global vector of a compute, a fix or a
        vector-style variable, or one column of a fix's global array."""
        m = REF_RE.match(arg)
        if not m:
            raise MdgpuError("Invalid special function in variable formula")
        kind, rid, idx = m.group(1), m.group(2), _indices(m.group(3), 1)
        if kind == "v":
            if rid not in self.vars:
                raise MdgpuError("Invalid special function in variable formula")
            if self.vars[rid][0] != "vector" or idx:
                raise MdgpuError("Mis-matched special function variable in variable formula")
            return self.vector(rid)
        sim = self._need_sim()
        if kind == "c":
            comp = getattr(sim, "computes", {}).get(rid)
            if comp is None:
                raise MdgpuError(f"Invalid compute ID '{rid}' in variable formula")
            if not idx and comp.vector_flag:
                return np.asarray(comp.vector(sim), dtype=float)
            raise MdgpuError("Mismatched compute in variable formula")
        fix = next((f for f in sim.fixes if f.id == rid), None)
        if fix is None:
            raise MdgpuError(f"Invalid fix ID '{rid}' in variable formula")
        self._fix_time_check(fix)
        if not idx and getattr(fix, "vector_flag", False):
            return np.array([fix.compute_vector(i) for i in range(fix.size_vector)], dtype=float)
        if idx and getattr(fix, "array_flag", False):
            if idx[0] > fix.size_array_cols:
                raise MdgpuError("Variable formula fix array is accessed out-of-range")
            return np.array([fix.compute_array(i, idx[0] - 1) for i in range(fix.size_array_rows)], dtype=float)
        raise MdgpuError("Mismatched fix in variable formula")

    # --- group and special functions ------------------------------------------------------
    def _call(self, func, args):
        if func in MASK_FUNCS:
            return atom_vars.mask_function(self._need_sim(), func, args, self._mode, self._error)
        if func in SPECIAL_FUNCS:
            if len(args) != 1:
                raise self._error(f"Invalid special function {func}() in variable formula")
            return _special(func, self._series(args[0]))
        sim = self._need_sim()
        if not args or not args[0]:
            raise self._error(f"Invalid {func}() function in variable formula")
        gname = args[0]
        if not sim.groups.exists(gname):
            raise self._error(f"Group {gname} in variable formula does not exist")
        bit = sim.groups.bit(gname)
        nargs = {"count": 1, "mass": 1, "charge": 1, "xcm": 2, "vcm": 2, "fcm": 2, "bound": 2,
                 "gyration": 1, "ke": 1, "angmom": 2, "torque": 2, "inertia": 2, "omega": 2}[func]
        if len(args) == nargs + 1 and func in ("count", "mass", "xcm", "vcm", "fcm", "bound", "gyration",
                                               "ke", "charge"):
            region = getattr(sim, "regions", {}).get(args[-1])
            if region is None:
                raise self._error(f"Region {args[-1]} in variable formula does not exist")
            if func == "charge":
                return 0.0
            return _region_function(sim, func, bit, region, args[1] if nargs == 2 else None, self._error)
        if len(args) != nargs:
            raise self._error(f"Invalid {func}() function in variable formula")
        if func == "charge":
            return 0.0  # atom_style atomic has no charges
        if func in ("angmom", "torque", "inertia", "omega"):
            raise MdgpuError(f"group function {func}() is not supported by mdgpu")
        return _group_function(sim, func, bit, args[1] if nargs == 2 else None, self._error)


def _special(func, values):
    """LAMMPS's special functions of a series of values (0 for an empty one)."""
    n = len(values)
    if func == "slope":
        if n < 2:
            return BIG
        x = np.arange(n, dtype=float)
        sx, sy, sxx, sxy = x.sum(), values.sum(), (x * x).sum(), (x * values).sum()
        den = n * sxx - sx * sx
        return float((n * sxy - sx * sy) / den) if den != 0.0 else BIG
    if n == 0:
        return 0.0
    if func == "sum":
        return float(values.sum())
    if func == "min":
        return float(values.min())
    if func == "max":
        return float(values.max())
    if func == "ave":
        return float(values.sum() / n)
    # trap: trapezoidal rule with unit spacing
    return float(values.sum() - 0.5 * (values[0] + values[-1]))


def _seq_sum(values, axis=0):
    """Sum in storage order, one atom after another (LAMMPS's loops in group.cpp)."""
    values = np.asarray(values, dtype=np.float64)
    if values.shape[axis] == 0:
        return np.zeros(values.shape[1:]) if values.ndim > 1 else 0.0
    return np.cumsum(values, axis=axis)[-1]


def _region_function(sim, func, bit, region, arg, error):
    """count mass xcm vcm fcm bound gyration ke of a group's atoms inside ``region`` (LAMMPS's
    region forms of the group functions, group.cpp's count/mass/xcm/... with a region): on
    the host, atoms summed in storage order."""
    if func in ("xcm", "vcm", "fcm") and arg not in DIMS:
        raise error(f"Invalid {func}() function in variable formula")
    st = atom_vars.host_state(sim)
    sel = st.in_group(bit) & region.contains(st.x)
    if func == "count":
        return float(np.count_nonzero(sel))
    m = st.per_atom_mass()[sel]
    if func == "bound":
        keys = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")
        if arg not in keys:
            raise error("Invalid bound() function in variable formula")
        if not sel.any():
            return BIG if arg.endswith("min") else -BIG
        col = st.x[sel, DIMS[arg[0]]]
        return float(col.min() if arg.endswith("min") else col.max())
    if func == "ke":
        v = st.v[sel]
        return float(0.5 * sim.units.mvv2e * _seq_sum(m * (v * v).sum(axis=1)))
    if func == "fcm":
        return float(_seq_sum(st.f[sel])[DIMS[arg]])
    mass = float(_seq_sum(m))
    if func == "mass":
        return mass
    if mass <= 0.0:
        return 0.0
    if func == "vcm":
        return float(_seq_sum(st.v[sel] * m[:, None])[DIMS[arg]] / mass)
    xu = st.unwrapped()[sel]
    xcm = _seq_sum(xu * m[:, None]) / mass
    if func == "xcm":
        return float(xcm[DIMS[arg]])
    d = xu - xcm
    return float(math.sqrt(float(_seq_sum(m * (d * d).sum(axis=1))) / mass))


def _group_function(sim, func, bit, arg, error):
    """count mass xcm vcm fcm bound gyration ke of one group (LAMMPS's group.cpp)."""
    be, st = sim.backend, sim.state
    if func in ("xcm", "vcm", "fcm"):
        if arg not in DIMS:
            raise error(f"Invalid {func}() function in variable formula")
    if func == "bound":
        keys = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")
        if arg not in keys:
            raise error("Invalid bound() function in variable formula")
        be.sync_to_host(st)  # no bounds primitive: the positions come to the host
        sel = st.in_group(bit)
        if not sel.any():
            return BIG if arg.endswith("min") else -BIG
        col = st.x[sel, DIMS[arg[0]]]
        return float(col.min() if arg.endswith("min") else col.max())

    def reduce(quantity, width=1):
        sc = be.scalars(np.zeros(width))
        be.group_reduce(st, bit, quantity, sc, 0)
        return np.asarray(sc.values(), dtype=float)

    if func == "count":
        return float(reduce("count")[0])
    if func == "mass":
        return float(reduce("mass")[0])
    if func == "ke":
        return float(0.5 * sim.units.mvv2e * reduce("mvv")[0])
    if func == "fcm":
        return float(reduce("f", 3)[DIMS[arg]])
    mass = float(reduce("mass")[0])
    if func in ("xcm", "vcm"):
        if mass <= 0.0:
            return 0.0
        return float(reduce("mx" if func == "xcm" else "mv", 3)[DIMS[arg]] / mass)
    # gyration: sqrt(sum m |x_unwrapped - xcm|^2 / M) about the group's centre of mass
    if mass <= 0.0:
        return 0.0
    xcm = reduce("mx", 3) / mass
    be.sync_to_host(st)
    sel = st.in_group(bit)
    d = st.unwrapped()[sel] - xcm
    m = st.per_atom_mass()[sel]
    return float(math.sqrt(float((m * (d * d).sum(axis=1)).sum()) / mass))
