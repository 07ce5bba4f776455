"""``variable`` styles index, string, equal and a safe evaluator for equal-style formulas.

The evaluator is a small recursive-descent parser (no Python ``eval``): numbers, + - * / ^ %,
comparisons, && || !, parentheses, math functions, ``v_name`` and thermo keywords.
Precedence follows LAMMPS: unary - and ! bind tightest, then ^, then * / %, then + -.
"""
from __future__ import annotations

import math
import re

from .. import parse
from ..errors import MdgpuError

NAME_RE = re.compile(r"^[A-Za-z0-9_]+$")
FUNCS1 = {"sqrt": math.sqrt, "exp": math.exp, "ln": math.log, "log": math.log10, "abs": abs,
          "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
          "atan": math.atan, "ceil": math.ceil, "floor": math.floor, "round": round}
FUNCS2 = {"atan2": math.atan2, "fmod": math.fmod}
CONSTANTS = {"PI": math.pi, "version": 20250722.0}
TOKEN_RE = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|([A-Za-z_][A-Za-z0-9_\[\]]*)"
                      r"|(\*\*|==|!=|<=|>=|&&|\|\||[-+*/^%()<>!,]))")


def _fmt(value: float) -> str:
    return f"{value:.15g}"


class Evaluator:
    def __init__(self, text: str, resolve):
        self.text = text
        self.resolve = resolve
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

    def parse(self) -> float:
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

    def _or(self):
        return self._binary(("||",), self._and, lambda o, a, b: float(bool(a) or bool(b)))

    def _and(self):
        return self._binary(("&&",), self._eq, lambda o, a, b: float(bool(a) and bool(b)))

    def _eq(self):
        return self._binary(("==", "!="), self._cmp, lambda o, a, b: float((a == b) == (o == "==")))

    def _cmp(self):
        ops = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}
        return self._binary(tuple(ops), self._add, lambda o, a, b: float(ops[o](a, b)))

    def _add(self):
        return self._binary(("+", "-"), self._mul, lambda o, a, b: a + b if o == "+" else a - b)

    def _mul(self):
        def apply(o, a, b):
            if o == "*":
                return a * b
            if b == 0.0:
                raise MdgpuError(f"divide by 0 in variable formula {self.text!r}")
            return a / b if o == "/" else math.fmod(a, b)
        return self._binary(("*", "/", "%"), self._pow, apply)

    def _pow(self):
        v = self._unary()
        while self._peek() in (("op", "^"), ("op", "**")):
            self._take()
            b = self._unary()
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
            return float(not self._unary())
        return self._atom()

    def _atom(self):
        kind, val = self._take()
        if kind == "num":
            return val
        if kind == "op" and val == "(":
            v = self._or()
            self._take(")")
            return v
        if kind == "name":
            if self._peek() == ("op", "("):
                self._take("(")
                args = [self._or()]
                while self._peek() == ("op", ","):
                    self._take()
                    args.append(self._or())
                self._take(")")
                return self._call(val, args)
            if val in CONSTANTS:
                return CONSTANTS[val]
            return self.resolve(val)
        raise MdgpuError(f"invalid syntax in variable formula {self.text!r}")

    def _call(self, name, args):
        try:
            if name in FUNCS1 and len(args) == 1:
                return float(FUNCS1[name](args[0]))
            if name in FUNCS2 and len(args) == 2:
                return float(FUNCS2[name](*args))
        except (ValueError, OverflowError):
            raise MdgpuError(f"invalid argument to {name}() in variable formula {self.text!r}") from None
        raise MdgpuError(f"unknown function {name}() with {len(args)} argument(s) in variable formula {self.text!r}")


class Variables:
    """Named variables; ``thermo(name)`` resolves thermo keywords in formulas."""

    def __init__(self, thermo=None):
        self.vars: dict[str, tuple[str, list[str]]] = {}
        self.thermo = thermo
        self._depth = 0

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
            if name in self.vars and self.vars[name][0] != "string":
                raise MdgpuError(f"cannot redefine variable {name} as a different style")
            self.vars[name] = ("string", list(args))
        elif style == "equal":
            if not args:
                raise MdgpuError("variable equal needs a formula")
            if name in self.vars and self.vars[name][0] != "equal":
                raise MdgpuError(f"cannot redefine variable {name} as a different style")
            self.vars[name] = ("equal", [" ".join(args)])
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
            self.vars[name] = ("loop", [str(k).zfill(width) for k in range(lo, hi + 1)])
        elif style in ("world", "universe", "uloop", "file", "atomfile", "format", "getenv",
                       "atom", "vector", "python", "timer", "internal"):
            raise MdgpuError(f"variable style {style} is not supported by mdgpu")
        else:
            raise MdgpuError(f"unknown variable style {style}")

    def next(self, name: str) -> bool:
        """Advance an index or loop variable; False (and the variable removed) when exhausted."""
        if name not in self.vars:
            raise MdgpuError(f"invalid variable {name} in next command")
        style, vals = self.vars[name]
        if style not in ("index", "loop"):
            raise MdgpuError(f"invalid variable style {style} with next command (index or loop only)")
        if len(vals) <= 1:
            del self.vars[name]
            return False
        self.vars[name] = (style, vals[1:])
        return True

    def text(self, name: str) -> str:
        """Value as substituted by ``$name``: equal-style variables are evaluated."""
        if name not in self.vars:
            raise MdgpuError(f"substitution for illegal variable {name}")
        style, vals = self.vars[name]
        if style == "equal":
            return _fmt(self.evaluate_formula(vals[0]))
        return vals[0]

    def evaluate_formula(self, formula: str) -> float:
        self._depth += 1
        try:
            if self._depth > 50:
                raise MdgpuError("variable formulas refer to each other in a loop")
            return Evaluator(formula, self._resolve).parse()
        finally:
            self._depth -= 1

    def _resolve(self, name: str) -> float:
        if name.startswith("v_"):
            vname = name[2:]
            if vname not in self.vars:
                raise MdgpuError(f"invalid variable name {name} in variable formula")
            style, vals = self.vars[vname]
            if style == "equal":
                return self.evaluate_formula(vals[0])
            try:
                return float(vals[0])
            except ValueError:
                raise MdgpuError(f"variable {vname} has non-numeric value {vals[0]!r}") from None
        if self.thermo is not None:
            return self.thermo(name)
        raise MdgpuError(f"invalid thermo keyword {name!r} in variable formula")
