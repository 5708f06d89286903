"""C-like functions and expressions imported from UPPAAL models, as IR extension nodes.

More than half of the public UPPAAL models keep data structures in small C-like functions (the
classic train-gate demo keeps its queue with ``enqueue``/``dequeue``/``front``/``tail``).  This
module gives such code a meaning that every back end shares:

* a small *function language* (:class:`FunctionDef` and the ``F*``/``S*`` node classes):
  ``int``/``bool`` locals and parameters (by value, or ``int &x`` by reference), bounded-int
  arrays, ``if``/``else``, bounded ``for``/``while``/``do``, ``return`` and calls between
  functions.  Functions never touch clocks; every loop terminates (see :data:`LOOP_CAP`);
* three IR extension nodes that embed it in guards and updates: :class:`CInt` (an integer
  expression such as ``front()``), :class:`CBool` (a condition such as ``full()``) and
  :class:`CStmt` (an update statement such as ``enqueue(e)``, carried by
  :class:`tafsm.ir.Effect`);
* one interpreter (the ``compile`` / ``compile_effect`` hooks that
  :class:`tafsm.semantics.System` calls), used by the runtime supervisor, trace replay and the
  zone checker alike;
* a symbolic executor (:class:`SymbolicEnv`) that unrolls the same code over the declared
  loop bounds into Z3 terms, for the SMT engine.

Semantics (UPPAAL's, as far as the subset goes): integers are mathematical integers checked
against their declared ranges on every assignment (a by-value parameter is assigned its
argument); an out-of-range assignment or array index raises :class:`tafsm.errors.RangeError`;
``/`` and ``%`` are C's (truncating); ``&&``, ``||`` and ``?:`` short-circuit; arguments and
operands are evaluated left to right, an assignment's target before its value; a function
without ``return`` returns 0.

Termination: a ``for (i : int[a, b])`` loop runs ``b - a + 1`` times.  A C-style ``for`` or a
``while``/``do`` loop has a *static bound* when the importer can see one (``i = c`` just before
or in the ``for`` header, ``i < E`` / ``i <= E`` / ``i != E`` with ``E`` bounded by declared
ranges, ``i++`` / ``i += k`` the only change of ``i`` in the body, no ``return`` in between is
needed); otherwise it runs under :data:`LOOP_CAP`: an execution that needs more iterations
raises :class:`tafsm.errors.SemanticsError` naming the function and the line.  The symbolic
executor unrolls a loop its static bound times, or ``max_unroll`` times for capped loops, and
says (``SymbolicEnv.complete``) whether that sufficed.

>>> from tafsm.functions import FunctionDef, FParam, FType, SBlock, SReturn, FBin, FLocal, FNum
>>> t = FType("int", 0, 10)
>>> inc = FunctionDef("inc", None, t, (FParam("v", 0, t),),
...                   SBlock((SReturn(FBin("+", FLocal("v", 0, t), FNum(1))),)), 1)
>>> print(inc)
int[0,10] inc(int[0,10] v)
{
    return v + 1;
}
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .errors import ModelError, RangeError, SemanticsError
from .expressions.carith import c_arith, c_compare, z3_c_div, z3_c_mod
from .expressions.intervals import TOP
from .expressions.z3terms import Leaf, Translator
from .expr import (
    BoolExpr,
    Index,
    IntExpr,
)

__all__ = [
    "LOOP_CAP",
    "INT_MIN",
    "INT_MAX",
    "FType",
    "FParam",
    "FunctionDef",
    "FNum",
    "FLocal",
    "FModel",
    "FIndex",
    "FUn",
    "FBin",
    "FCond",
    "FAssign",
    "FIncDec",
    "FCall",
    "SBlock",
    "SLocal",
    "SExpr",
    "SIf",
    "SWhile",
    "SDo",
    "SFor",
    "SRange",
    "SReturn",
    "CInt",
    "CBool",
    "CStmt",
    "SymbolicEnv",
    "symbolic_call",
    "fexpr_text",
    "writes_model",
]

#: Iterations a loop without a static bound may run (per execution of the loop) before the
#: interpreter raises :class:`~tafsm.errors.SemanticsError`.
LOOP_CAP = 65536

#: UPPAAL's range of a plain ``int``.
INT_MIN, INT_MAX = -32768, 32767


# --------------------------------------------------------------------------------------------
# types


@dataclass(frozen=True)
class FType:
    """``int[lo, hi]`` / ``bool`` / ``void``, an array of ``size`` cells when ``size`` is set."""

    kind: str  # "int" | "bool" | "void"
    lo: int = INT_MIN
    hi: int = INT_MAX
    size: int | None = None

    def key(self) -> tuple:
        return ("type", self.kind, self.lo, self.hi, self.size)

    @property
    def scalar(self) -> FType:
        return FType(self.kind, self.lo, self.hi, None)

    def base_text(self) -> str:
        if self.kind == "int":
            return "int" if (self.lo, self.hi) == (INT_MIN, INT_MAX) else f"int[{self.lo},{self.hi}]"
        return self.kind

    def decl_text(self, name: str, ref: bool = False) -> str:
        dims = f"[{self.size}]" if self.size is not None else ""
        return f"{self.base_text()} {'&' if ref else ''}{name}{dims}"


@dataclass(frozen=True)
class FParam:
    """A parameter: its name, frame slot and type; ``ref`` for ``int &x``."""

    name: str
    slot: int
    type: FType
    ref: bool = False

    def key(self) -> tuple:
        return ("param", self.name, self.slot, self.type.key(), self.ref)


# --------------------------------------------------------------------------------------------
# expressions of the function language


class FExpr:
    """Base of function-language expressions."""

    __slots__ = ()
    is_bool = False

    def key(self) -> tuple:
        raise NotImplementedError

    def children(self) -> tuple[FExpr, ...]:
        return ()

    def __str__(self) -> str:
        return fexpr_text(self)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self})"


class FNum(FExpr):
    __slots__ = ("value",)

    def __init__(self, value: int):
        self.value = int(value)

    def key(self) -> tuple:
        return ("num", self.value)


class FLocal(FExpr):
    """A local variable or parameter of the enclosing function (frame slot ``slot``)."""

    __slots__ = ("name", "slot", "type", "ref")

    def __init__(self, name: str, slot: int, type: FType, ref: bool = False):
        self.name = name
        self.slot = slot
        self.type = type
        self.ref = ref

    @property
    def is_bool(self) -> bool:  # type: ignore[override]
        return self.type.kind == "bool"

    def key(self) -> tuple:
        return ("local", self.name, self.slot, self.type.key(), self.ref)


class FModel(FExpr):
    """A name of the model: a bounded integer (``kind="var"``), or a constant, parameter or
    template argument (``kind="value"``), resolved in the function's scope at compile time."""

    __slots__ = ("name", "kind")

    def __init__(self, name: str, kind: str = "var"):
        self.name = name
        self.kind = kind

    def key(self) -> tuple:
        return ("model", self.name, self.kind)


class FIndex(FExpr):
    __slots__ = ("base", "index")

    def __init__(self, base: FLocal | FModel, index: FExpr):
        self.base = base
        self.index = index

    @property
    def is_bool(self) -> bool:  # type: ignore[override]
        return isinstance(self.base, FLocal) and self.base.type.kind == "bool"

    def children(self) -> tuple[FExpr, ...]:
        return (self.base, self.index)

    def key(self) -> tuple:
        return ("index", self.base.key(), self.index.key())


class FUn(FExpr):
    """``-a``, ``!a`` or ``~a``."""

    __slots__ = ("op", "arg")

    def __init__(self, op: str, arg: FExpr):
        self.op = op
        self.arg = arg

    @property
    def is_bool(self) -> bool:  # type: ignore[override]
        return self.op == "!"

    def children(self) -> tuple[FExpr, ...]:
        return (self.arg,)

    def key(self) -> tuple:
        return ("un", self.op, self.arg.key())


_CMP = ("<", "<=", "==", "!=", ">=", ">")
_LOGIC = ("&&", "||")
_ARITH = ("+", "-", "*", "/", "%", "<<", ">>", "&", "|", "^", "<?", ">?")


class FBin(FExpr):
    """A binary operator: arithmetic (C), comparison, ``&&``/``||`` (short-circuit),
    bitwise, ``<?`` (min) and ``>?`` (max)."""

    __slots__ = ("op", "left", "right")

    def __init__(self, op: str, left: FExpr, right: FExpr):
        if op not in _CMP + _LOGIC + _ARITH:
            raise ValueError(f"unknown operator {op!r}")
        self.op = op
        self.left = left
        self.right = right

    @property
    def is_bool(self) -> bool:  # type: ignore[override]
        return self.op in _CMP or self.op in _LOGIC

    def children(self) -> tuple[FExpr, ...]:
        return (self.left, self.right)

    def key(self) -> tuple:
        return ("bin", self.op, self.left.key(), self.right.key())


class FCond(FExpr):
    """``c ? a : b``."""

    __slots__ = ("cond", "then", "other")

    def __init__(self, cond: FExpr, then: FExpr, other: FExpr):
        self.cond = cond
        self.then = then
        self.other = other

    @property
    def is_bool(self) -> bool:  # type: ignore[override]
        return self.then.is_bool and self.other.is_bool

    def children(self) -> tuple[FExpr, ...]:
        return (self.cond, self.then, self.other)

    def key(self) -> tuple:
        return ("cond", self.cond.key(), self.then.key(), self.other.key())


class FAssign(FExpr):
    """``target op value`` for ``op`` in ``= += -= *= /= %= |= &= ^= <<= >>=``."""

    __slots__ = ("op", "target", "value")

    def __init__(self, op: str, target: FExpr, value: FExpr):
        self.op = op
        self.target = target
        self.value = value

    def children(self) -> tuple[FExpr, ...]:
        return (self.target, self.value)

    def key(self) -> tuple:
        return ("assign", self.op, self.target.key(), self.value.key())


class FIncDec(FExpr):
    """``++x``, ``x++``, ``--x``, ``x--``."""

    __slots__ = ("op", "prefix", "target")

    def __init__(self, op: str, prefix: bool, target: FExpr):
        self.op = op
        self.prefix = prefix
        self.target = target

    def children(self) -> tuple[FExpr, ...]:
        return (self.target,)

    def key(self) -> tuple:
        return ("incdec", self.op, self.prefix, self.target.key())


class FCall(FExpr):
    """A call of ``fn`` (a :class:`FunctionDef`) with argument expressions."""

    __slots__ = ("fn", "args")

    def __init__(self, fn: FunctionDef, args: Sequence[FExpr]):
        self.fn = fn
        self.args = tuple(args)

    @property
    def is_bool(self) -> bool:  # type: ignore[override]
        return self.fn.ret.kind == "bool"

    def children(self) -> tuple[FExpr, ...]:
        return self.args

    def key(self) -> tuple:
        return ("call", "template" if self.fn.owner else "global", self.fn.name,
                tuple(a.key() for a in self.args))


# --------------------------------------------------------------------------------------------
# statements


class FStmt:
    __slots__ = ()
    line = 0

    def key(self) -> tuple:
        raise NotImplementedError


class SBlock(FStmt):
    __slots__ = ("items", "line")

    def __init__(self, items: Sequence[FStmt], line: int = 0):
        self.items = tuple(items)
        self.line = line

    def key(self) -> tuple:
        return ("block", tuple(s.key() for s in self.items))


class SLocal(FStmt):
    """A local declaration; ``init`` an expression, a tuple of expressions (array) or None
    (zero)."""

    __slots__ = ("name", "slot", "type", "init", "line")

    def __init__(self, name: str, slot: int, type: FType, init: Any = None, line: int = 0):
        self.name = name
        self.slot = slot
        self.type = type
        self.init = init
        self.line = line

    def key(self) -> tuple:
        if isinstance(self.init, tuple):
            ik: Any = ("list", tuple(e.key() for e in self.init))
        else:
            ik = None if self.init is None else self.init.key()
        return ("local", self.name, self.slot, self.type.key(), ik)


class SExpr(FStmt):
    __slots__ = ("expr", "line")

    def __init__(self, expr: FExpr, line: int = 0):
        self.expr = expr
        self.line = line

    def key(self) -> tuple:
        return ("expr", self.expr.key())


class SIf(FStmt):
    __slots__ = ("cond", "then", "other", "line")

    def __init__(self, cond: FExpr, then: FStmt, other: FStmt | None = None, line: int = 0):
        self.cond = cond
        self.then = then
        self.other = other
        self.line = line

    def key(self) -> tuple:
        return ("if", self.cond.key(), self.then.key(),
                None if self.other is None else self.other.key())


class SWhile(FStmt):
    """``while (cond) body``; ``bound`` the static iteration bound (None: :data:`LOOP_CAP`)."""

    __slots__ = ("cond", "body", "bound", "line")

    def __init__(self, cond: FExpr, body: FStmt, bound: int | None = None, line: int = 0):
        self.cond = cond
        self.body = body
        self.bound = bound
        self.line = line

    def key(self) -> tuple:
        return ("while", self.cond.key(), self.body.key())


class SDo(FStmt):
    """``do body while (cond);``."""

    __slots__ = ("body", "cond", "bound", "line")

    def __init__(self, body: FStmt, cond: FExpr, bound: int | None = None, line: int = 0):
        self.body = body
        self.cond = cond
        self.bound = bound
        self.line = line

    def key(self) -> tuple:
        return ("do", self.body.key(), self.cond.key())


class SFor(FStmt):
    """``for (init; cond; step) body`` (any part may be None)."""

    __slots__ = ("init", "cond", "step", "body", "bound", "line")

    def __init__(self, init: FExpr | None, cond: FExpr | None, step: FExpr | None, body: FStmt,
                 bound: int | None = None, line: int = 0):
        self.init = init
        self.cond = cond
        self.step = step
        self.body = body
        self.bound = bound
        self.line = line

    def key(self) -> tuple:
        k = lambda e: None if e is None else e.key()
        return ("for", k(self.init), k(self.cond), k(self.step), self.body.key())


class SRange(FStmt):
    """``for (name : int[lo, hi]) body``: the variable lives in frame slot ``slot``."""

    __slots__ = ("name", "slot", "lo", "hi", "body", "line")

    def __init__(self, name: str, slot: int, lo: int, hi: int, body: FStmt, line: int = 0):
        self.name = name
        self.slot = slot
        self.lo = lo
        self.hi = hi
        self.body = body
        self.line = line

    def key(self) -> tuple:
        return ("range", self.name, self.slot, self.lo, self.hi, self.body.key())


class SReturn(FStmt):
    __slots__ = ("value", "line")

    def __init__(self, value: FExpr | None = None, line: int = 0):
        self.value = value
        self.line = line

    def key(self) -> tuple:
        return ("return", None if self.value is None else self.value.key())


# --------------------------------------------------------------------------------------------
# function definitions


class FunctionDef:
    """A function: ``owner`` is None for a global function, else its template's name (which
    is informative: :meth:`key` only records *whether* the function is template-local).

    ``nslots`` frame cells hold parameters and locals (an array takes ``size`` consecutive
    cells; a by-reference parameter one cell holding the reference).  ``line``/``file`` say
    where it was written (not part of :meth:`key`).
    """

    __slots__ = ("name", "owner", "ret", "params", "body", "nslots", "line", "file",
                 "_writes_model", "_writes_params")

    def __init__(self, name: str, owner: str | None, ret: FType, params: Sequence[FParam],
                 body: SBlock, nslots: int, line: int | None = None, file: str | None = None):
        self.name = name
        self.owner = owner
        self.ret = ret
        self.params = tuple(params)
        self.body = body
        self.nslots = nslots
        self.line = line
        self.file = file
        self._writes_model, self._writes_params = _analyse_writes(self)

    def key(self) -> tuple:
        return ("function", "template" if self.owner else "global", self.name, self.ret.key(),
                tuple(p.key() for p in self.params), self.nslots, self.body.key())

    @property
    def writes_model(self) -> bool:
        """Does a call change the model's variables (directly, through callees, or through
        a by-reference parameter)?"""
        return self._writes_model

    @property
    def writes_params(self) -> frozenset[int]:
        """Indices of by-reference parameters the function may assign."""
        return self._writes_params

    @property
    def where(self) -> str:
        scope = f"template {self.owner}" if self.owner else "global declarations"
        line = f", line {self.line}" if self.line is not None else ""
        return f"function {self.name} ({scope}{line})"

    def __hash__(self) -> int:
        return hash((self.owner, self.name))

    def __str__(self) -> str:
        params = ", ".join(p.type.decl_text(p.name, p.ref) for p in self.params)
        head = f"{self.ret.base_text()} {self.name}({params})"
        return head + "\n" + _stmt_text(self.body, 0).rstrip("\n")

    def __repr__(self) -> str:
        return f"FunctionDef({self.owner or ''}.{self.name})"


def _root(e: FExpr) -> FExpr:
    while isinstance(e, FIndex):
        e = e.base
    return e


def _analyse_writes(fn: FunctionDef) -> tuple[bool, frozenset[int]]:
    ref_slots = {p.slot: i for i, p in enumerate(fn.params) if p.ref}
    model = False
    params: set[int] = set()

    def target(t: FExpr) -> None:
        nonlocal model
        r = _root(t)
        if isinstance(r, FModel):
            model = True
        elif isinstance(r, FLocal) and r.ref and r.slot in ref_slots:
            params.add(ref_slots[r.slot])

    def expr(e: FExpr | None) -> None:
        nonlocal model
        if e is None:
            return
        if isinstance(e, (FAssign, FIncDec)):
            target(e.target)
        if isinstance(e, FCall):
            if e.fn._writes_model:
                model = True
            for k in e.fn._writes_params:
                target(e.args[k])
        for c in e.children():
            expr(c)

    def stmt(s: FStmt | None) -> None:
        if s is None:
            return
        if isinstance(s, SBlock):
            for x in s.items:
                stmt(x)
        elif isinstance(s, SLocal):
            for e in (s.init if isinstance(s.init, tuple) else (s.init,)):
                expr(e)
        elif isinstance(s, SExpr):
            expr(s.expr)
        elif isinstance(s, SIf):
            expr(s.cond)
            stmt(s.then)
            stmt(s.other)
        elif isinstance(s, (SWhile, SDo)):
            expr(s.cond)
            stmt(s.body)
        elif isinstance(s, SFor):
            expr(s.init)
            expr(s.cond)
            expr(s.step)
            stmt(s.body)
        elif isinstance(s, SRange):
            stmt(s.body)
        elif isinstance(s, SReturn):
            expr(s.value)

    stmt(fn.body)
    return model, frozenset(params)


def writes_model(e: FExpr) -> bool:
    """Does evaluating ``e`` (at model scope) change a model variable?"""
    if isinstance(e, (FAssign, FIncDec)) and isinstance(_root(e.target), FModel):
        return True
    if isinstance(e, FCall) and (e.fn.writes_model or e.fn.writes_params):
        return True
    return any(writes_model(c) for c in e.children())


# --------------------------------------------------------------------------------------------
# C text

_FPREC = {"||": 4, "&&": 5, "|": 6, "^": 7, "&": 8, "==": 9, "!=": 9, "<": 10, "<=": 10,
          ">=": 10, ">": 10, "<?": 11, ">?": 11, "<<": 12, ">>": 12, "+": 13, "-": 13,
          "*": 14, "/": 14, "%": 14}


def fexpr_text(e: FExpr, prec: int = 0) -> str:
    """UPPAAL text of a function-language expression (parenthesised where needed; the text
    parses back to the same tree)."""
    if isinstance(e, FNum):
        return str(e.value)
    if isinstance(e, (FLocal, FModel)):
        return e.name
    if isinstance(e, FIndex):
        return f"{fexpr_text(e.base, 20)}[{fexpr_text(e.index)}]"
    if isinstance(e, FCall):
        return f"{e.fn.name}({', '.join(fexpr_text(a, 3) for a in e.args)})"
    if isinstance(e, FIncDec):
        t = fexpr_text(e.target, 20)
        s = f"{e.op}{t}" if e.prefix else f"{t}{e.op}"
        return s if prec <= 15 else f"({s})"
    if isinstance(e, FUn):
        a = fexpr_text(e.arg, 16)
        s = f"-({a})" if e.op == "-" and isinstance(e.arg, FNum) else f"{e.op}{a}"
        return s if prec <= 15 else f"({s})"
    if isinstance(e, FBin):
        p = _FPREC[e.op]
        s = f"{fexpr_text(e.left, p)} {e.op} {fexpr_text(e.right, p + 1)}"
        return s if prec <= p else f"({s})"
    if isinstance(e, FCond):
        s = f"{fexpr_text(e.cond, 4)} ? {fexpr_text(e.then, 3)} : {fexpr_text(e.other, 3)}"
        return s if prec <= 3 else f"({s})"
    if isinstance(e, FAssign):
        s = f"{fexpr_text(e.target, 3)} {e.op} {fexpr_text(e.value, 2)}"
        return s if prec <= 2 else f"({s})"
    raise TypeError(f"cannot print {e!r}")


def _stmt_text(s: FStmt, depth: int) -> str:
    pad = "    " * depth
    if isinstance(s, SBlock):
        inner = "".join(_stmt_text(x, depth + 1) for x in s.items)
        return f"{pad}{{\n{inner}{pad}}}\n"
    if isinstance(s, SLocal):
        init = ""
        if isinstance(s.init, tuple):
            init = " = {" + ", ".join(fexpr_text(e, 3) for e in s.init) + "}"
        elif s.init is not None:
            init = f" = {fexpr_text(s.init, 3)}"
        return f"{pad}{s.type.decl_text(s.name)}{init};\n"
    if isinstance(s, SExpr):
        return f"{pad}{fexpr_text(s.expr)};\n"
    if isinstance(s, SReturn):
        return f"{pad}return{'' if s.value is None else ' ' + fexpr_text(s.value)};\n"
    if isinstance(s, SIf):
        out = f"{pad}if ({fexpr_text(s.cond)})\n{_sub(s.then, depth)}"
        if s.other is not None:
            out += f"{pad}else\n{_sub(s.other, depth)}"
        return out
    if isinstance(s, SWhile):
        return f"{pad}while ({fexpr_text(s.cond)})\n{_sub(s.body, depth)}"
    if isinstance(s, SDo):
        return f"{pad}do\n{_sub(s.body, depth)}{pad}while ({fexpr_text(s.cond)});\n"
    if isinstance(s, SFor):
        part = lambda e: "" if e is None else fexpr_text(e)
        return (f"{pad}for ({part(s.init)}; {part(s.cond)}; {part(s.step)})\n"
                f"{_sub(s.body, depth)}")
    if isinstance(s, SRange):
        return f"{pad}for ({s.name} : int[{s.lo},{s.hi}])\n{_sub(s.body, depth)}"
    raise TypeError(f"cannot print {s!r}")


def _sub(s: FStmt, depth: int) -> str:
    """A nested statement: always a braced block, so the text reparses to the same tree."""
    if isinstance(s, SBlock):
        return _stmt_text(s, depth)
    return _stmt_text(SBlock((s,)), depth)


# --------------------------------------------------------------------------------------------
# the interpreter

ValFn = Callable[[Any, Any], Any]  # (vals, frame) -> value


_arith = c_arith
_cmp = c_compare


_COMPOUND = {"+=": "+", "-=": "-", "*=": "*", "/=": "/", "%=": "%", "|=": "|", "&=": "&",
             "^=": "^", "<<=": "<<", ">>=": ">>"}


class _Ret:
    __slots__ = ("value",)

    def __init__(self, value: Any):
        self.value = value


class _Ctx:
    """Compilation context: the system and the resolver of model names for one scope."""

    def __init__(self, system: Any, resolve: Callable[[str], tuple[str, Any]], glob: _Ctx | None):
        self.system = system
        self.resolve = resolve
        self.glob = glob if glob is not None else self
        self.functions: dict[int, Callable[..., Any]] = {}
        self.fn_objs: dict[int, FunctionDef] = {}


def _context(system: Any, resolve: Callable[[str], tuple[str, Any]]) -> _Ctx:
    cache = system.__dict__.setdefault("_tafsm_fn_contexts", {})
    hit = cache.get(id(resolve))
    if hit is not None:
        return hit[1]
    glob_hit = cache.get("global")
    if glob_hit is None:
        gres = system._resolver(None, None, {})
        gctx = _Ctx(system, gres, None)
        cache["global"] = (gres, gctx)
    else:
        gctx = glob_hit[1]
    ctx = _Ctx(system, resolve, gctx)
    cache[id(resolve)] = (resolve, ctx)
    return ctx


def _lvalue(e: FExpr, ctx: _Ctx) -> Callable[[Any, Any], tuple[Any, int, int, int, str]]:
    """Compile an assignable expression into ``(vals, frame) -> (cells, i, lo, hi, label)``."""
    if isinstance(e, FLocal):
        slot, t, name = e.slot, e.type, e.name
        if t.size is not None:
            raise ModelError(f"array '{name}' assigned as a whole")
        if e.ref:
            return lambda vals, frame: frame[slot]
        lo, hi = t.lo, t.hi
        return lambda vals, frame: (frame, slot, lo, hi, name)
    if isinstance(e, FModel):
        kind, what = ctx.resolve(e.name)
        if kind != "slot":
            raise ModelError(f"'{e.name}' is not a variable and cannot be assigned")
        off, decl = what
        if decl.size is not None:
            raise ModelError(f"array '{e.name}' assigned as a whole")
        lo, hi, name = decl.lo, decl.hi, e.name
        return lambda vals, frame: (vals, off, lo, hi, name)
    if isinstance(e, FIndex):
        idx = _expr(e.index, ctx)
        base = e.base
        name = base.name
        if isinstance(base, FLocal):
            t = base.type
            size, slot, lo, hi = t.size, base.slot, t.lo, t.hi
            if base.ref:
                raise ModelError(f"array parameter '{name}' passed by reference")

            def local_cell(vals: Any, frame: Any) -> tuple[Any, int, int, int, str]:
                i = idx(vals, frame)
                if not 0 <= i < size:  # type: ignore[operator]
                    raise RangeError(f"index {i} out of bounds for {name}[{size}]")
                return frame, slot + i, lo, hi, f"{name}[{i}]"
            return local_cell
        kind, what = ctx.resolve(name)
        if kind != "slot":
            raise ModelError(f"'{name}' is not a variable and cannot be assigned")
        off, decl = what
        n, lo, hi = decl.size, decl.lo, decl.hi

        def model_cell(vals: Any, frame: Any) -> tuple[Any, int, int, int, str]:
            i = idx(vals, frame)
            if not 0 <= i < n:
                raise RangeError(f"index {i} out of bounds for {name}[{n}]")
            return vals, off + i, lo, hi, f"{name}[{i}]"
        return model_cell
    raise ModelError(f"'{fexpr_text(e)}' cannot be assigned")


def _store(cells: Any, i: int, lo: int, hi: int, label: str, v: int) -> None:
    if not lo <= v <= hi:
        raise RangeError(f"{label} = {v} is outside its range [{lo}, {hi}]")
    cells[i] = v


def _expr(e: FExpr, ctx: _Ctx) -> ValFn:
    """Compile an expression into ``(vals, frame) -> value`` (bools as Python bools)."""
    if isinstance(e, FNum):
        v = e.value
        return lambda vals, frame: v
    if isinstance(e, FLocal):
        slot = e.slot
        if e.type.size is not None:
            raise ModelError(f"array '{e.name}' used without an index")
        if e.ref:
            def deref(vals: Any, frame: Any) -> int:
                cells, i = frame[slot][0], frame[slot][1]
                return cells[i]
            return deref
        return lambda vals, frame: frame[slot]
    if isinstance(e, FModel):
        kind, what = ctx.resolve(e.name)
        if kind == "value":
            if not isinstance(what, int):
                raise ModelError(f"array '{e.name}' used without an index")
            v = what
            return lambda vals, frame: v
        if kind == "slot":
            off, decl = what
            if decl.size is not None:
                raise ModelError(f"array '{e.name}' used without an index")
            return lambda vals, frame: vals[off]
        raise ModelError(f"'{e.name}' ({kind}) cannot be used in a function expression")
    if isinstance(e, FIndex):
        base = e.base
        if isinstance(base, FModel):
            kind, what = ctx.resolve(base.name)
            idx = _expr(e.index, ctx)
            name = base.name
            if kind == "value":
                arr = tuple(what)  # type: ignore[arg-type]
                n = len(arr)

                def const_cell(vals: Any, frame: Any) -> int:
                    i = idx(vals, frame)
                    if not 0 <= i < n:
                        raise RangeError(f"index {i} out of bounds for {name}[{n}]")
                    return arr[i]
                return const_cell
        cell = _lvalue(e, ctx)

        def read_cell(vals: Any, frame: Any) -> int:
            c = cell(vals, frame)
            return c[0][c[1]]
        return read_cell
    if isinstance(e, FUn):
        a = _expr(e.arg, ctx)
        if e.op == "-":
            return lambda vals, frame: -a(vals, frame)
        if e.op == "!":
            return lambda vals, frame: not a(vals, frame)
        if e.op == "~":
            return lambda vals, frame: ~int(a(vals, frame))
        if e.op == "+":
            return a
        raise ModelError(f"unknown operator {e.op!r}")
    if isinstance(e, FBin):
        a = _expr(e.left, ctx)
        b = _expr(e.right, ctx)
        op = e.op
        if op == "&&":
            return lambda vals, frame: bool(a(vals, frame)) and bool(b(vals, frame))
        if op == "||":
            return lambda vals, frame: bool(a(vals, frame)) or bool(b(vals, frame))
        if op in _CMP:
            return lambda vals, frame: _cmp(op, int(a(vals, frame)), int(b(vals, frame)))
        if op == "+":
            return lambda vals, frame: int(a(vals, frame)) + int(b(vals, frame))
        if op == "-":
            return lambda vals, frame: int(a(vals, frame)) - int(b(vals, frame))
        return lambda vals, frame: _arith(op, int(a(vals, frame)), int(b(vals, frame)))
    if isinstance(e, FCond):
        c = _expr(e.cond, ctx)
        t = _expr(e.then, ctx)
        f = _expr(e.other, ctx)
        return lambda vals, frame: t(vals, frame) if c(vals, frame) else f(vals, frame)
    if isinstance(e, FAssign):
        lv = _lvalue(e.target, ctx)
        val = _expr(e.value, ctx)
        op = _COMPOUND.get(e.op)

        def assign(vals: Any, frame: Any) -> int:
            cells, i, lo, hi, label = lv(vals, frame)
            v = int(val(vals, frame))
            if op is not None:
                v = _arith(op, cells[i], v)
            _store(cells, i, lo, hi, label, v)
            return v
        return assign
    if isinstance(e, FIncDec):
        lv = _lvalue(e.target, ctx)
        d = 1 if e.op == "++" else -1
        prefix = e.prefix

        def incdec(vals: Any, frame: Any) -> int:
            cells, i, lo, hi, label = lv(vals, frame)
            old = cells[i]
            _store(cells, i, lo, hi, label, old + d)
            return old + d if prefix else old
        return incdec
    if isinstance(e, FCall):
        return _call(e, ctx)
    raise ModelError(f"cannot compile {e!r}")


def _call(e: FCall, ctx: _Ctx) -> ValFn:
    fn = e.fn
    body_ctx = ctx.glob if fn.owner is None else ctx
    run = _function(fn, body_ctx)
    binders: list[Callable[[Any, Any, list[Any]], None]] = []
    for p, a in zip(fn.params, e.args):
        binders.append(_binder(fn, p, a, ctx))

    def call(vals: Any, frame: Any) -> Any:
        new = [0] * fn.nslots
        for bind in binders:
            bind(vals, frame, new)
        return run(vals, new)
    return call


def _binder(fn: FunctionDef, p: FParam, a: FExpr, ctx: _Ctx) -> Callable[[Any, Any, list[Any]], None]:
    slot, t = p.slot, p.type
    if t.size is not None:  # an array, by value: copy its cells
        if isinstance(a, FLocal) and a.type.size == t.size and not a.ref:
            src = a.slot
            n = t.size

            def copy_local(vals: Any, frame: Any, new: list[Any]) -> None:
                for k in range(n):
                    _store(new, slot + k, t.lo, t.hi, f"{p.name}[{k}]", frame[src + k])
            return copy_local
        if isinstance(a, FModel):
            kind, what = ctx.resolve(a.name)
            n = t.size
            if kind == "value":
                arr = tuple(what)  # type: ignore[arg-type]

                def copy_const(vals: Any, frame: Any, new: list[Any]) -> None:
                    for k in range(n):
                        _store(new, slot + k, t.lo, t.hi, f"{p.name}[{k}]", arr[k])
                return copy_const
            off = what[0]

            def copy_model(vals: Any, frame: Any, new: list[Any]) -> None:
                for k in range(n):
                    _store(new, slot + k, t.lo, t.hi, f"{p.name}[{k}]", vals[off + k])
            return copy_model
        raise ModelError(f"argument '{fexpr_text(a)}' of {fn.where} is not an array of "
                         f"{t.size} cells")
    if p.ref:
        lv = _lvalue(a, ctx)

        def bind_ref(vals: Any, frame: Any, new: list[Any]) -> None:
            new[slot] = lv(vals, frame)
        return bind_ref
    val = _expr(a, ctx)
    lo, hi, name = t.lo, t.hi, p.name
    is_bool = t.kind == "bool"

    def bind_value(vals: Any, frame: Any, new: list[Any]) -> None:
        v = val(vals, frame)
        v = int(bool(v)) if is_bool else int(v)
        _store(new, slot, lo, hi, f"{fn.name}: parameter {name}", v)
    return bind_value


def _function(fn: FunctionDef, ctx: _Ctx) -> Callable[[Any, list[Any]], Any]:
    """The compiled body of ``fn`` in ``ctx`` (cached; returns the result value)."""
    got = ctx.functions.get(id(fn))
    if got is not None and ctx.fn_objs[id(fn)] is fn:
        return got
    body = _stmt(fn.body, ctx, fn)
    is_bool = fn.ret.kind == "bool"

    def run(vals: Any, frame: list[Any]) -> Any:
        r = body(vals, frame)
        if r is None:
            return False if is_bool else 0
        return bool(r.value) if is_bool else int(r.value)
    ctx.functions[id(fn)] = run
    ctx.fn_objs[id(fn)] = fn
    return run


StmtFn = Callable[[Any, list[Any]], "_Ret | None"]


def _stmt(s: FStmt, ctx: _Ctx, fn: FunctionDef) -> StmtFn:
    if isinstance(s, SBlock):
        fs = [_stmt(x, ctx, fn) for x in s.items]

        def block(vals: Any, frame: list[Any]) -> _Ret | None:
            for f in fs:
                r = f(vals, frame)
                if r is not None:
                    return r
            return None
        return block
    if isinstance(s, SLocal):
        t, slot, name = s.type, s.slot, s.name
        if t.size is not None:
            inits = [_expr(x, ctx) for x in s.init] if isinstance(s.init, tuple) else None
            n = t.size

            def local_array(vals: Any, frame: list[Any]) -> None:
                for k in range(n):
                    v = int(inits[k](vals, frame)) if inits is not None else 0
                    if inits is not None:
                        _store(frame, slot + k, t.lo, t.hi, f"{name}[{k}]", v)
                    else:
                        frame[slot + k] = 0
            return local_array
        init = _expr(s.init, ctx) if s.init is not None else None
        is_bool = t.kind == "bool"

        def local(vals: Any, frame: list[Any]) -> None:
            if init is None:
                frame[slot] = 0
                return
            v = init(vals, frame)
            _store(frame, slot, t.lo, t.hi, name, int(bool(v)) if is_bool else int(v))
            return
        return local
    if isinstance(s, SExpr):
        f = _expr(s.expr, ctx)

        def expr_stmt(vals: Any, frame: list[Any]) -> None:
            f(vals, frame)
        return expr_stmt
    if isinstance(s, SReturn):
        if s.value is None:
            return lambda vals, frame: _Ret(0)
        v = _expr(s.value, ctx)
        return lambda vals, frame: _Ret(v(vals, frame))
    if isinstance(s, SIf):
        c = _expr(s.cond, ctx)
        t_ = _stmt(s.then, ctx, fn)
        o = _stmt(s.other, ctx, fn) if s.other is not None else None

        def if_stmt(vals: Any, frame: list[Any]) -> _Ret | None:
            if c(vals, frame):
                return t_(vals, frame)
            return o(vals, frame) if o is not None else None
        return if_stmt
    if isinstance(s, (SWhile, SDo, SFor)):
        cond = _expr(s.cond, ctx) if s.cond is not None else (lambda vals, frame: True)
        body = _stmt(s.body, ctx, fn)
        init = _expr(s.init, ctx) if isinstance(s, SFor) and s.init is not None else None
        step = _expr(s.step, ctx) if isinstance(s, SFor) and s.step is not None else None
        cap = s.bound if s.bound is not None else LOOP_CAP
        test_first = not isinstance(s, SDo)
        what = f"{fn.where}: the loop at line {s.line}"
        static = s.bound is not None

        def loop(vals: Any, frame: list[Any]) -> _Ret | None:
            if init is not None:
                init(vals, frame)
            n = 0
            first = True
            while True:
                if (test_first or not first) and not cond(vals, frame):
                    return None
                first = False
                n += 1
                if n > cap:
                    raise SemanticsError(
                        f"{what} ran more than {cap} iterations"
                        + (" (its static bound)" if static else " (tafsm's loop cap)"))
                r = body(vals, frame)
                if r is not None:
                    return r
                if step is not None:
                    step(vals, frame)
        return loop
    if isinstance(s, SRange):
        body = _stmt(s.body, ctx, fn)
        slot, lo, hi = s.slot, s.lo, s.hi

        def range_loop(vals: Any, frame: list[Any]) -> _Ret | None:
            for v in range(lo, hi + 1):
                frame[slot] = v
                r = body(vals, frame)
                if r is not None:
                    return r
            return None
        return range_loop
    raise ModelError(f"cannot compile statement {s!r}")


# --------------------------------------------------------------------------------------------
# IR extension nodes


class CInt(IntExpr):
    """An integer expression of the C-like language (a call, ``?:``, bitwise ...), evaluated on
    the discrete state.  Pure: it never changes the model's variables."""

    __slots__ = ("expr",)
    precedence = 100

    def __init__(self, expr: FExpr):
        self.expr = expr

    def key(self) -> tuple:
        return ("c-int", self.expr.key())

    def __str__(self) -> str:
        return _atomic_text(self.expr)

    def compile(self, system: Any, resolve: Callable[[str], tuple[str, Any]]) -> Callable[[Sequence[int]], int]:
        f = _expr(self.expr, _context(system, resolve))
        return lambda vals: int(f(vals, None))


class CBool(BoolExpr):
    """A condition of the C-like language (e.g. a call of a ``bool`` function).  Pure."""

    __slots__ = ("expr",)
    precedence = 100

    def __init__(self, expr: FExpr):
        self.expr = expr

    def key(self) -> tuple:
        return ("c-bool", self.expr.key())

    def __str__(self) -> str:
        return _atomic_text(self.expr)

    def compile(self, system: Any, resolve: Callable[[str], tuple[str, Any]]) -> Callable[[Sequence[int]], bool]:
        f = _expr(self.expr, _context(system, resolve))
        return lambda vals: bool(f(vals, None))


class CStmt:
    """An update statement of the C-like language (``enqueue(e)``, ``a[i++] = 3`` ...), the
    ``stmt`` of a :class:`tafsm.ir.Effect`."""

    __slots__ = ("expr",)

    def __init__(self, expr: FExpr):
        self.expr = expr

    def key(self) -> tuple:
        return ("c-stmt", self.expr.key())

    def __str__(self) -> str:
        return fexpr_text(self.expr, 3)

    def __repr__(self) -> str:
        return f"CStmt({self})"

    def __hash__(self) -> int:
        return hash(self.key())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, CStmt) and other.key() == self.key()

    def compile_effect(self, system: Any, resolve: Callable[[str], tuple[str, Any]]) -> Callable[[list[int]], None]:
        f = _expr(self.expr, _context(system, resolve))

        def effect(vals: list[int]) -> None:
            f(vals, None)
        return effect


def _atomic_text(e: FExpr) -> str:
    if isinstance(e, (FCall, FNum, FLocal, FModel, FIndex)):
        return fexpr_text(e)
    return f"({fexpr_text(e)})"


# --------------------------------------------------------------------------------------------
# symbolic execution (for the Z3 engine)


class _Z3InContext:
    """The z3 module with the value constructors bound to one context (``SymbolicEnv(ctx=)``)."""

    def __init__(self, mod: Any, ctx: Any):
        self._mod = mod
        self._ctx = ctx

    def IntVal(self, v: Any) -> Any:  # noqa: N802 - z3's spelling
        return self._mod.IntVal(v, self._ctx)

    def BoolVal(self, v: Any) -> Any:  # noqa: N802
        return self._mod.BoolVal(v, self._ctx)

    def Solver(self) -> Any:  # noqa: N802
        return self._mod.Solver(ctx=self._ctx)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._mod, name)


#: Resource limit (Z3 ``rlimit``, deterministic) of the check that ends the unrolling of a loop
#: without a static bound early.
PRUNE_RLIMIT = 200000


class SymbolicEnv:
    """Symbolic execution of IR expressions, updates and imported functions over Z3 terms.

    The state is a list of Z3 integer terms, one per variable cell in the layout of
    :class:`tafsm.semantics.System` (``System.var_slots``); ``vals`` is updated in place by
    :meth:`update`.  Loops are unrolled their static bound times (``max_unroll`` for loops
    without one); branches are executed one after the other under guards and merged with
    ``If``, so the result is exact for every path the unrolling covers.

    Parameters
    ----------
    system : tafsm.semantics.System
        The flattened network (for the cell layout, constants and template arguments).
    process : int or None
        The process whose scope names are resolved in (None: global scope only).
    vals : sequence of z3 terms (or Python ints)
        The current value of every variable cell.
    params : mapping, optional
        Z3 terms for symbolic parameters (default: their values in ``system``).
    max_unroll : int
        Unrolling depth of loops without a static bound.  Unrolling stops earlier as soon as
        no path that has not raised can still be in the loop (decided by a small Z3 check
        with a deterministic resource limit), so loops bounded by declared ranges (a counter
        ``int[0,10] n`` incremented in the body) cost only the iterations they can run.
    z3 : module, optional
        The z3 module (imported on demand).
    ctx : z3.Context, optional
        Build every term in this context (default: Z3's main context).  The state terms
        ``vals`` and ``params`` must live in the same context.

    Attributes
    ----------
    ok : z3 BoolRef
        True iff no range error, bad index, division by zero, negative shift count or static
        loop bound overrun happened on the path (the SMT engine treats ``Not(ok)`` like the
        interpreter's :class:`~tafsm.errors.RangeError` / :class:`~tafsm.errors.SemanticsError`).
    complete : z3 BoolRef
        True iff, on every path that has not raised, every loop without a static bound
        finished within its unrolling and every bitwise operation stayed within the 64-bit
        encoding.  ``Not(complete)`` satisfiable means the encoding is incomplete: report
        UNKNOWN, or raise ``max_unroll``.

    Examples
    --------
    >>> import z3
    >>> from tafsm.missions import get_model
    >>> from tafsm.semantics import System
    >>> from tafsm.ir import Assign
    >>> from tafsm.expr import Ref
    >>> s = System(get_model("vtxo"))
    >>> cells = [z3.Int(f"v{i}") for i in range(len(s.var_names))]
    >>> env = SymbolicEnv(s, 0, cells, z3=z3)
    >>> env.update(Assign(Ref("obj"), Ref("obj") + 1))
    >>> env.vals[0]
    1 + v0
    """

    def __init__(self, system: Any, process: int | None, vals: Sequence[Any],
                 params: Mapping[str, Any] | None = None, max_unroll: int = 64, z3: Any = None,
                 ctx: Any = None):
        if z3 is None:
            import z3 as z3mod

            z3 = z3mod
        if ctx is not None:
            z3 = _Z3InContext(z3, ctx)
        self.z3 = z3
        self.ctx = ctx
        self.system = system
        self.vals: list[Any] = [z3.IntVal(v) if isinstance(v, int) else v for v in vals]
        self.params = dict(params or {})
        self.max_unroll = max_unroll
        self.ok = z3.BoolVal(True)
        self.complete = z3.BoolVal(True)
        self.active = z3.BoolVal(True)
        self._global = system._resolver(None, None, {})
        self._resolve: Any = self._global
        self._scope: Any = None
        self.scope(process)

    # ---- public entry points ------------------------------------------------------------
    def scope(self, process: int | None) -> SymbolicEnv:
        """Resolve names in ``process``'s scope from now on (the state, ``ok`` and
        ``complete`` carry over): for a joint transition, evaluate every participant's guard on
        the pre-state, then apply the updates edge by edge (sender first), switching scope."""
        system = self.system
        if process is None:
            self._resolve, self._scope = self._global, None
        else:
            p = system.processes[process]
            self._resolve = system._resolver(p.name, p.template,
                                             {a.name: v for a, v in zip(p.template.args, p.args)})
            self._scope = p.template
        return self

    def int_term(self, e: IntExpr) -> Any:
        """The Z3 integer term of an IR integer expression."""
        return self._as_int(self._ir(e, self._resolve))

    def bool_term(self, e: BoolExpr) -> Any:
        """The Z3 Boolean term of an IR data condition (no clock constraints)."""
        return self._as_bool(self._ir(e, self._resolve))

    # The former names, kept while callers outside tafsm switch (they shadowed the builtins).
    int = int_term
    bool = bool_term

    def update(self, u: Any) -> None:
        """Apply an :class:`~tafsm.ir.Assign` or :class:`~tafsm.ir.Effect` to :attr:`vals`
        (a :class:`~tafsm.ir.Reset` is a clock update and is refused)."""
        from .ir import Assign, Effect

        if isinstance(u, Assign):
            tgt = u.target
            base = tgt.base if isinstance(tgt, Index) else tgt
            kind, what = self._resolve(base.name)
            if kind != "slot":
                raise ModelError(f"assignment to '{base.name}', which is not a variable")
            off, decl = what
            idx = self.int_term(tgt.index) if isinstance(tgt, Index) else None
            v = self.int_term(u.value)
            self._write(self.vals, off, decl.size, idx, v, decl.lo, decl.hi)
            return
        if isinstance(u, Effect):
            stmt = u.stmt
            if not isinstance(stmt, CStmt):
                raise ModelError(f"unknown effect {stmt!r}")
            self._fexpr(stmt.expr, self._resolve, None)
            return
        raise ModelError(f"{u} is not a data update")

    def call(self, fn: FunctionDef, args: Sequence[Any]) -> Any:
        """Symbolically call ``fn`` on argument terms (by-value parameters only)."""
        return self._invoke(fn, [("value", a) for a in args])

    # ---- helpers ------------------------------------------------------------------------
    def _as_int(self, t: Any) -> Any:
        z3 = self.z3
        if isinstance(t, int):
            return z3.IntVal(t)
        if z3.is_bool(t):
            return z3.If(t, z3.IntVal(1), z3.IntVal(0))
        return t

    def _as_bool(self, t: Any) -> Any:
        z3 = self.z3
        if isinstance(t, bool):
            return z3.BoolVal(t)
        if isinstance(t, int):
            return z3.BoolVal(t != 0)
        if z3.is_bool(t):
            return t
        return t != 0

    def _fail_unless(self, cond: Any) -> None:
        z3 = self.z3
        self.ok = z3.simplify(z3.And(self.ok, z3.Implies(self.active, cond)))

    def _exact_unless(self, cond: Any) -> None:
        """The encoding is exact on the current path only if ``cond`` holds (else
        :attr:`complete` becomes false there; paths that already raised do not count)."""
        z3 = self.z3
        self.complete = z3.simplify(z3.And(self.complete,
                                           z3.Implies(z3.And(self.active, self.ok), cond)))

    def _no_live_path(self) -> bool:
        """No path that has not raised is active (a small deterministic Z3 check)."""
        z3 = self.z3
        f = z3.simplify(z3.And(self.active, self.ok))
        if z3.is_false(f):
            return True
        s = z3.Solver()
        s.set("rlimit", PRUNE_RLIMIT)
        s.add(f)
        return s.check() == z3.unsat

    def _concrete(self, t: Any) -> int | None:
        z3 = self.z3
        t = z3.simplify(self._as_int(t))
        return t.as_long() if z3.is_int_value(t) else None

    def _under(self, t: Any) -> Any:
        """``t`` simplified under the current path condition (its conjuncts set to true).

        Sound because every value computed on a path matters only where the path is taken
        (writes, failures, branch conditions and results are all guarded by it); it turns
        ``If(c, 1, 0)`` back into ``1`` inside the branch ``c``, so loop counters and array
        indices stay concrete along each unrolled path."""
        z3 = self.z3
        if isinstance(t, int) or z3.is_const(t):
            return t
        a = self.active
        if z3.is_true(a):
            return t
        subs = []
        for c in (a.children() if z3.is_and(a) else [a]):
            if z3.is_not(c):
                subs.append((c.arg(0), z3.BoolVal(False)))
            else:
                subs.append((c, z3.BoolVal(True)))
        if not subs:
            return t
        return z3.simplify(z3.substitute(t, *subs))

    def _read(self, cells: Sequence[Any], base: int, size: int | None, idx: Any) -> Any:
        z3 = self.z3
        if size is None:
            return self._under(cells[base])
        idx = self._under(idx)
        k = self._concrete(idx)
        if k is not None:
            if not 0 <= k < size:
                self._fail_unless(z3.BoolVal(False))
                return z3.IntVal(0)
            return self._under(cells[base + k])
        idx = self._as_int(idx)
        self._fail_unless(z3.And(idx >= 0, idx < size))
        out = cells[base + size - 1]
        for j in range(size - 2, -1, -1):
            out = z3.If(idx == j, cells[base + j], out)
        return self._under(out)

    def _write(self, cells: list[Any], base: int, size: int | None, idx: Any, v: Any,
               lo: int, hi: int) -> None:
        z3 = self.z3
        v = self._as_int(v)
        self._fail_unless(z3.And(v >= lo, v <= hi))
        if size is None:
            cells[base] = z3.simplify(z3.If(self.active, v, cells[base]))
            return
        idx = self._under(idx)
        k = self._concrete(idx)
        if k is not None:
            if not 0 <= k < size:
                self._fail_unless(z3.BoolVal(False))
                return
            cells[base + k] = z3.simplify(z3.If(self.active, v, cells[base + k]))
            return
        idx = self._as_int(idx)
        self._fail_unless(z3.And(idx >= 0, idx < size))
        for j in range(size):
            cells[base + j] = z3.simplify(z3.If(z3.And(self.active, idx == j), v, cells[base + j]))

    def _name(self, name: str, resolve: Any) -> tuple[str, Any]:
        from .names import lookup

        kind, what = resolve(name)
        if kind == "value" and name in self.params:
            r = lookup(self.system.network, self._scope if resolve is self._resolve else None, name)
            if r is not None and r[0] == "param":
                return ("term", self.params[name])
        return kind, what

    # ---- IR expressions -----------------------------------------------------------------
    def _leaf(self, name: str, resolve: Any) -> Leaf:
        """What ``name`` denotes on the current path (cells simplified under the path
        condition, numerals as Python ints so that indices and divisors fold)."""
        kind, what = self._name(name, resolve)
        if kind == "term":
            return Leaf((what,), (TOP,))
        if kind == "value":
            if isinstance(what, int):
                return Leaf((what,), ((what, what),))
            return Leaf(tuple(what), tuple((x, x) for x in what), True)
        if kind == "slot":
            off, decl = what
            if decl.size is None:
                return Leaf((self._lit(self._under(self.vals[off])),), (TOP,))
            return Leaf(_PathCells(self, off, decl.size), (TOP,) * decl.size, True)
        raise ModelError(f"'{name}' ({kind}) is not an integer")

    def _lit(self, t: Any) -> Any:
        z3 = self.z3
        return t.as_long() if z3.is_int_value(t) else t

    def _guard(self, cond: Any) -> None:
        """Short-circuit hook of the translator: operands after the first of ``&&``/``||``
        are evaluated under ``cond``."""
        stack = self.__dict__.setdefault("_guards", [])
        if cond is None:
            self.active = stack.pop()
        else:
            stack.append(self.active)
            self.active = self.z3.And(self.active, self.z3.BoolVal(cond) if isinstance(cond, bool)
                                      else cond)

    def _ir(self, e: Any, resolve: Any) -> Any:
        """The Z3 term of an IR expression, by the shared translator
        (:class:`tafsm.expressions.z3terms.Translator`); where it is undefined (a bad index,
        a division by zero) the path fails (:attr:`ok`)."""
        tr = Translator(lambda name: self._leaf(name, resolve),
                        extension=lambda node: (self._fexpr(node.expr, resolve, None), True),
                        on_guard=self._guard)
        if isinstance(e, BoolExpr):
            v, df = tr.bool_term(e)
        else:
            v, df, _ = tr.int_term(e)
        if df is not True:
            self._fail_unless(self._as_bool(df))
        return v

    def _arith(self, op: str, a: Any, b: Any) -> Any:
        z3 = self.z3
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op in ("/", "%"):
            self._fail_unless(b != 0)
            return z3_c_div(a, b) if op == "/" else z3_c_mod(a, b)
        if op == "<?":
            return z3.If(a <= b, a, b)
        if op == ">?":
            return z3.If(a >= b, a, b)
        if op in ("<<", ">>"):
            # Python's shifts (the interpreter's): exact, a negative count raises
            self._fail_unless(b >= 0)
            k = self._concrete(b)
            if k is not None:
                if k < 0:
                    return z3.IntVal(0)
                return a * (2 ** k) if op == "<<" else a / (2 ** k)  # z3 div: floor for > 0
            self._exact_unless(b <= 62)  # a symbolic count: enumerated up to 62
            out = z3.IntVal(0)
            for j in range(62, -1, -1):
                out = z3.If(b == j, a * (2 ** j) if op == "<<" else a / (2 ** j), out)
            return out
        if op in ("&", "|", "^"):
            ka, kb = self._concrete(a), self._concrete(b)
            if ka is not None and kb is not None:
                return z3.IntVal(_arith(op, ka, kb))
            lim = 2 ** 63  # two's complement on 64 bits is exact for operands in range
            self._exact_unless(z3.And(a >= -lim, a < lim, b >= -lim, b < lim))
            A, B = z3.Int2BV(a, 64), z3.Int2BV(b, 64)
            r = {"&": lambda: A & B, "|": lambda: A | B, "^": lambda: A ^ B}[op]()
            return z3.BV2Int(r, is_signed=True)
        raise ModelError(f"unknown operator {op!r}")

    def _cmp(self, op: str, a: Any, b: Any) -> Any:
        return {"<": lambda: a < b, "<=": lambda: a <= b, "==": lambda: a == b,
                "!=": lambda: a != b, ">=": lambda: a >= b, ">": lambda: a > b}[op]()

    # ---- function language ---------------------------------------------------------------
    def _lref(self, e: FExpr, resolve: Any, frame: list[Any] | None) -> tuple[list[Any], int, int | None, Any, int, int]:
        """An assignable place: (cells, base, size, index term or None, lo, hi)."""
        if isinstance(e, FLocal):
            assert frame is not None
            if e.ref:
                return frame[e.slot]  # type: ignore[no-any-return]
            return frame, e.slot, None, None, e.type.lo, e.type.hi
        if isinstance(e, FModel):
            kind, what = resolve(e.name)
            if kind != "slot":
                raise ModelError(f"'{e.name}' cannot be assigned")
            off, decl = what
            return self.vals, off, None, None, decl.lo, decl.hi
        if isinstance(e, FIndex):
            idx = self._as_int(self._fexpr(e.index, resolve, frame))
            base = e.base
            if isinstance(base, FLocal):
                assert frame is not None
                return frame, base.slot, base.type.size, idx, base.type.lo, base.type.hi
            kind, what = resolve(base.name)
            if kind != "slot":
                raise ModelError(f"'{base.name}' cannot be assigned")
            off, decl = what
            return self.vals, off, decl.size, idx, decl.lo, decl.hi
        raise ModelError(f"'{fexpr_text(e)}' cannot be assigned")

    def _load(self, place: tuple[list[Any], int, int | None, Any, int, int]) -> Any:
        cells, base, size, idx, _lo, _hi = place
        return self._read(cells, base, size, idx)

    def _fexpr(self, e: FExpr, resolve: Any, frame: list[Any] | None) -> Any:
        z3 = self.z3
        if isinstance(e, FNum):
            return z3.IntVal(e.value)
        if isinstance(e, FLocal):
            return self._load(self._lref(e, resolve, frame))
        if isinstance(e, FModel):
            kind, what = self._name(e.name, resolve)
            if kind == "term":
                return what
            if kind == "value":
                return z3.IntVal(what)
            return self._under(self.vals[what[0]])
        if isinstance(e, FIndex):
            if isinstance(e.base, FModel):
                kind, what = resolve(e.base.name)
                if kind == "value":
                    arr = [z3.IntVal(x) for x in what]
                    idx = self._as_int(self._fexpr(e.index, resolve, frame))
                    return self._read(arr, 0, len(arr), idx)
            return self._load(self._lref(e, resolve, frame))
        if isinstance(e, FUn):
            a = self._fexpr(e.arg, resolve, frame)
            if e.op == "-":
                return -self._as_int(a)
            if e.op == "!":
                return z3.Not(self._as_bool(a))
            if e.op == "+":
                return a
            return -self._as_int(a) - 1  # ~a
        if isinstance(e, FBin):
            op = e.op
            if op in _LOGIC:
                a = self._as_bool(self._fexpr(e.left, resolve, frame))
                saved = self.active
                self.active = z3.And(saved, a if op == "&&" else z3.Not(a))
                b = self._as_bool(self._fexpr(e.right, resolve, frame))
                self.active = saved
                return z3.And(a, b) if op == "&&" else z3.Or(a, b)
            a = self._as_int(self._fexpr(e.left, resolve, frame))
            b = self._as_int(self._fexpr(e.right, resolve, frame))
            if op in _CMP:
                return self._cmp(op, a, b)
            return self._arith(op, a, b)
        if isinstance(e, FCond):
            c = self._as_bool(self._fexpr(e.cond, resolve, frame))
            saved = self.active
            self.active = z3.And(saved, c)
            t = self._fexpr(e.then, resolve, frame)
            self.active = z3.And(saved, z3.Not(c))
            f = self._fexpr(e.other, resolve, frame)
            self.active = saved
            if e.is_bool:
                return z3.If(c, self._as_bool(t), self._as_bool(f))
            return z3.If(c, self._as_int(t), self._as_int(f))
        if isinstance(e, FAssign):
            place = self._lref(e.target, resolve, frame)
            v = self._as_int(self._fexpr(e.value, resolve, frame))
            op = _COMPOUND.get(e.op)
            if op is not None:
                v = self._arith(op, self._as_int(self._load(place)), v)
            cells, base, size, idx, lo, hi = place
            self._write(cells, base, size, idx, v, lo, hi)
            return v
        if isinstance(e, FIncDec):
            place = self._lref(e.target, resolve, frame)
            old = self._as_int(self._load(place))
            new = old + (1 if e.op == "++" else -1)
            cells, base, size, idx, lo, hi = place
            self._write(cells, base, size, idx, new, lo, hi)
            return new if e.prefix else old
        if isinstance(e, FCall):
            args: list[tuple[str, Any]] = []
            for p, a in zip(e.fn.params, e.args):
                if p.type.size is not None:
                    if isinstance(a, FLocal):
                        assert frame is not None
                        args.append(("array", [frame[a.slot + k] for k in range(p.type.size)]))
                    else:
                        kind, what = resolve(a.name)  # type: ignore[attr-defined]
                        if kind == "value":
                            args.append(("array", [z3.IntVal(x) for x in what]))
                        else:
                            args.append(("array", [self.vals[what[0] + k]
                                                   for k in range(p.type.size)]))
                elif p.ref:
                    args.append(("ref", self._lref(a, resolve, frame)))
                else:
                    args.append(("value", self._fexpr(a, resolve, frame)))
            return self._invoke(e.fn, args, resolve)
        raise ModelError(f"cannot encode {e!r}")

    def _invoke(self, fn: FunctionDef, args: Sequence[tuple[str, Any]], resolve: Any = None) -> Any:
        z3 = self.z3
        if resolve is None:
            resolve = self._resolve
        body_resolve = self._global if fn.owner is None else resolve
        frame: list[Any] = [z3.IntVal(0) for _ in range(fn.nslots)]
        for p, (kind, a) in zip(fn.params, args):
            if kind == "array":
                for k, t in enumerate(a):
                    self._write(frame, p.slot + k, None, None, self._as_int(t), p.type.lo, p.type.hi)
            elif kind == "ref":
                cells, base, size, idx, lo, hi = a
                if size is not None:  # a reference to one array cell, bound (and checked) now
                    k = self._concrete(idx)
                    if k is None:
                        self._fail_unless(z3.And(idx >= 0, idx < size))
                        frame[p.slot] = (cells, base, size, idx, lo, hi)
                    elif 0 <= k < size:
                        frame[p.slot] = (cells, base + k, None, None, lo, hi)
                    else:
                        self._fail_unless(z3.BoolVal(False))
                        frame[p.slot] = ([z3.IntVal(0)], 0, None, None, lo, hi)
                else:
                    frame[p.slot] = (cells, base, None, None, lo, hi)
            else:
                v = self._as_int(self._as_bool(a)) if p.type.kind == "bool" else self._as_int(a)
                self._write(frame, p.slot, None, None, v, p.type.lo, p.type.hi)
        saved = self.active
        ret: Any = z3.BoolVal(False) if fn.ret.kind == "bool" else z3.IntVal(0)
        ret_stack = getattr(self, "_ret_stack", [])
        self._ret_stack = ret_stack
        ret_stack.append([ret, fn])
        self._stmt(fn.body, body_resolve, frame)
        out = ret_stack.pop()[0]
        self.active = saved
        return out

    def _stmt(self, s: FStmt, resolve: Any, frame: list[Any]) -> None:
        z3 = self.z3
        if isinstance(s, SBlock):
            for x in s.items:
                self._stmt(x, resolve, frame)
            return
        if isinstance(s, SLocal):
            t = s.type
            if t.size is not None:
                for k in range(t.size):
                    v = self._fexpr(s.init[k], resolve, frame) if isinstance(s.init, tuple) \
                        else z3.IntVal(0)
                    self._write(frame, s.slot + k, None, None, self._as_int(v), t.lo, t.hi) \
                        if isinstance(s.init, tuple) else \
                        frame.__setitem__(s.slot + k, z3.If(self.active, z3.IntVal(0),
                                                            frame[s.slot + k]))
                return
            if s.init is None:
                frame[s.slot] = z3.If(self.active, z3.IntVal(0), frame[s.slot])
                return
            v = self._fexpr(s.init, resolve, frame)
            v = self._as_int(self._as_bool(v)) if t.kind == "bool" else self._as_int(v)
            self._write(frame, s.slot, None, None, v, t.lo, t.hi)
            return
        if isinstance(s, SExpr):
            self._fexpr(s.expr, resolve, frame)
            return
        if isinstance(s, SReturn):
            top = self._ret_stack[-1]
            if s.value is not None:
                v = self._fexpr(s.value, resolve, frame)
                v = self._as_bool(v) if top[1].ret.kind == "bool" else self._as_int(v)
                top[0] = z3.simplify(z3.If(self.active, v, top[0]))
            self.active = z3.BoolVal(False)
            return
        if isinstance(s, SIf):
            c = self._as_bool(self._fexpr(s.cond, resolve, frame))
            a = self.active
            self.active = z3.And(a, c)
            self._stmt(s.then, resolve, frame)
            at = self.active
            self.active = z3.And(a, z3.Not(c))
            if s.other is not None:
                self._stmt(s.other, resolve, frame)
            self.active = z3.simplify(z3.Or(at, self.active))
            return
        if isinstance(s, SRange):
            for v in range(s.lo, s.hi + 1):
                frame[s.slot] = z3.IntVal(v)
                self._stmt(s.body, resolve, frame)
            return
        if isinstance(s, (SWhile, SDo, SFor)):
            static = s.bound is not None
            n = s.bound if static else self.max_unroll
            if isinstance(s, SFor) and s.init is not None:
                self._fexpr(s.init, resolve, frame)
            exited = z3.BoolVal(False)
            first = isinstance(s, SDo)
            for it in range(n):
                if first:
                    first = False
                else:
                    c = self._as_bool(self._fexpr(s.cond, resolve, frame)) \
                        if s.cond is not None else z3.BoolVal(True)
                    exited = z3.Or(exited, z3.And(self.active, z3.Not(c)))
                    self.active = z3.And(self.active, c)
                self._stmt(s.body, resolve, frame)
                if isinstance(s, SFor) and s.step is not None:
                    self._fexpr(s.step, resolve, frame)
                self.active = z3.simplify(self.active)
                if not static and (it + 1) & it == 0 and self._no_live_path():  # 1, 2, 4, ...
                    # every path still in the loop has raised: nothing more to unroll
                    self.active = z3.simplify(exited)
                    return
            c = self._as_bool(self._fexpr(s.cond, resolve, frame)) \
                if s.cond is not None else z3.BoolVal(True)
            overflow = z3.simplify(z3.And(self.active, c))
            if static:  # the interpreter raises past the static bound
                self.ok = z3.simplify(z3.And(self.ok, z3.Not(overflow)))
            else:  # the interpreter would go on (up to LOOP_CAP): the unrolling is too short
                self.complete = z3.simplify(z3.And(self.complete,
                                                   z3.Not(z3.And(self.ok, overflow))))
            self.active = z3.simplify(z3.Or(exited, z3.And(self.active, z3.Not(c))))
            return
        raise ModelError(f"cannot encode statement {s!r}")


class _PathCells:
    """The cells of an array variable, read lazily on the current path (see ``_leaf``)."""

    __slots__ = ("env", "off", "size")

    def __init__(self, env: SymbolicEnv, off: int, size: int):
        self.env, self.off, self.size = env, off, size

    def __len__(self) -> int:
        return self.size

    def __getitem__(self, k: int) -> Any:
        if not 0 <= k < self.size:
            raise IndexError(k)
        return self.env._lit(self.env._under(self.env.vals[self.off + k]))


def symbolic_call(fn: FunctionDef, arg_terms: Sequence[Any], env: SymbolicEnv) -> Any:
    """Unroll a call of ``fn`` on Z3 argument terms in ``env`` (see :class:`SymbolicEnv`);
    returns the result term and updates ``env.vals`` / ``env.ok`` / ``env.complete``."""
    return env.call(fn, arg_terms)
