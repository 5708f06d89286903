"""UPPAAL-style queries on the tafsm IR: parser, AST and compiled state formulas.

Query forms
-----------
==============================  ==============================  =========================
text                            AST class                       meaning
==============================  ==============================  =========================
``E<> p``                       :class:`Reach` (p)              some run reaches ``p``
``A[] p``                       :class:`Invariant` (p)          ``p`` holds in every reachable state
``E[] p``                       :class:`PossiblyAlways` (p)     some maximal run stays in ``p``
``A<> p``                       :class:`Eventually` (p)         every maximal run reaches ``p``
``p --> q``                     :class:`LeadsTo` (p, q, None)   whenever ``p``, eventually ``q``
``p --> q within D``            :class:`LeadsTo` (p, q, D)      whenever ``p``, ``q`` within ``D``
``sup{p}: e`` / ``sup: e``      :class:`Sup` (p, e)             least upper bound of ``e`` over
                                                                reachable states satisfying ``p``
``inf{p}: e`` / ``inf: e``      :class:`Inf` (p, e)             greatest lower bound of ``e``
==============================  ==============================  =========================

``within D`` is a tafsm extension (bounded response, checked with an observer clock); ``D`` is
an integer expression over constants and parameters.  ``e`` in ``sup``/``inf`` is a clock or an
integer expression.

State formulas
--------------
A state formula is a :class:`tafsm.expr.BoolExpr` tree made of the core expression nodes plus
two new atoms:

* :class:`LocAtom` ``(process, location)`` -- written ``P.loc``: process ``P`` is in ``loc``;
* :class:`Deadlock` ``()`` -- written ``deadlock``: no discrete transition is possible now or
  after any delay.

Data atoms reuse :mod:`tafsm.expr`: ``Cmp``/``And``/``Or``/``Not``/``BoolConst`` over integer
expressions (``IntConst``, ``Ref``, ``Index``, ``BinOp``, ``Neg``).  Names are *qualified* the
way :class:`tafsm.semantics.System` names them:

* ``Ref(name, "int")`` -- a bounded integer: ``"n"`` (global) or ``"P.n"`` (local to process
  ``P``), exactly the keys of ``System.var_slots``; arrays are ``Index(Ref(...), i)``;
* ``Ref(name, "const")`` -- a constant: ``"K"`` (global) or ``"P.K"`` (template-local constant
  of process ``P``); :func:`const_value` gives its value;
* ``Ref(name, "param")`` -- a model parameter (kept symbolic, for the SMT engine);
* template arguments (``P.id``) and quantified variables are substituted by ``IntConst``.

Clock atoms are :class:`tafsm.expr.ClockConstraint` with qualified clock names as in
``System.clock_names`` (``"x"`` global, ``"Mission.t2"`` local): ``x ~ e``, ``x - y ~ e``
(``~`` in ``< <= == >= >``; ``x != e`` is ``Not(x == e)``; ``e`` may mention integers, which
are then evaluated on the discrete state).  Constant sub-expressions are folded.

Grammar and precedence (lowest first): ``forall``/``exists`` (the body extends as far as
possible), ``imply`` (right associative), ``or``, ``and``, ``not``, ``||``, ``&&``,
``== !=``, ``< <= >= >``, ``+ -``, ``* / %``, unary ``- + !``, postfix ``[i]`` and ``.name``.
The keyword forms ``not and or`` bind more loosely than ``! && ||`` (as in UPPAAL).
``forall (i : int[a,b]) p``, ``exists (i : int[a,b]) p`` and ``sum (i : int[a,b]) e`` are
expanded at parse time over the (constant) range; the body of ``sum`` is an additive
expression.  ``T(1).loc`` names the process instantiating template ``T`` with argument ``1``
(UPPAAL's process arrays, ``NetworkBuilder.system``).  An integer used as a condition means
``!= 0``.

Compiled form
-------------
:func:`compile_formula` turns a state formula into a :class:`StateFormula` for one
:class:`~tafsm.semantics.System`: negations are pushed to the atoms and the formula becomes a
DNF, a tuple of :class:`Term`; each term is

* ``discrete``: predicates ``f(locs, vals) -> bool`` (maximal clock-free sub-formulas are
  compiled whole, so the DNF stays small),
* ``clocks``: :class:`ClockAtom` ``(xi, yi, op, bound)`` with ``bound(vals) -> int``; on a
  discrete state :meth:`StateFormula.zone_terms` turns them into difference constraints
  ``(i, j, raw)`` in the DBM encoding of :mod:`verification.dbm`,
* ``deadlock``: ``None`` (no deadlock literal), ``True`` (requires deadlock) or ``False``
  (requires no deadlock).

The formula holds at ``(locs, vals, v)`` iff some term's predicates hold, ``v`` satisfies its
constraints and the deadlock literal agrees.  :meth:`StateFormula.clock_constants` gives the
constants each clock is compared with (for LU bounds).

Query files
-----------
:func:`load_query_file` reads one query per line; ``//`` starts a comment; an annotation line
``// @id NAME expected=holds|fails kind=KIND`` applies to the next query.

>>> from tafsm.models import fischer
>>> net = fischer.build(n=2, k=2)
>>> q = parse_query("A[] forall (i : int[1,2]) forall (j : int[1,2]) i != j imply "
...                 "!(P(i).cs && P(j).cs)", net)
>>> print(q)
A[] !(P1.cs && P2.cs) && !(P2.cs && P1.cs)
>>> print(parse_query("P1.req --> P1.cs within 2 * K", net))
P1.req --> P1.cs within 2 * K
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from tafsm.errors import ModelError
from tafsm.expr import (
    FALSE,
    NEGATE,
    TRUE,
    And,
    BinOp,
    BoolConst,
    BoolExpr,
    ClockConstraint,
    ClockRef,
    Cmp,
    Expr,
    Index,
    IntConst,
    IntExpr,
    Neg,
    Not,
    Or,
    Ref,
    walk,
)
from tafsm.ir import Network, Query, Template
from tafsm.expressions.carith import c_arith
from tafsm.expressions.intervals import TOP, Interval, interval, select
from tafsm.semantics import Constraint, System, atom_constraints

__all__ = [
    "ClockAtom",
    "Deadlock",
    "Eventually",
    "Inf",
    "Invariant",
    "LeadsTo",
    "LocAtom",
    "PossiblyAlways",
    "QueryAST",
    "QuerySyntaxError",
    "Reach",
    "StateFormula",
    "Sup",
    "Term",
    "compile_formula",
    "const_value",
    "int_range",
    "load_query_file",
    "parse_formula",
    "parse_query",
    "query_resolver",
]


class QuerySyntaxError(ModelError):
    """A query that does not parse or does not make sense for the model.

    ``column`` is the 1-based column of the offending token in ``text``.
    """

    def __init__(self, message: str, text: str, column: int):
        self.column = column
        self.text = text
        super().__init__(f"column {column}: {message}", f"query '{text}'")


# --------------------------------------------------------------------------------------------
# AST: new atoms


class LocAtom(BoolExpr):
    """``P.loc``: process ``process`` is in location ``location``."""

    __slots__ = ("location", "process")

    def __init__(self, process: str, location: str):
        self.process = process
        self.location = location

    def key(self) -> tuple:
        return ("loc", self.process, self.location)

    def __str__(self) -> str:
        return f"{self.process}.{self.location}"


class Deadlock(BoolExpr):
    """``deadlock``: no discrete transition is possible now or after any delay."""

    __slots__ = ()

    def key(self) -> tuple:
        return ("deadlock",)

    def __str__(self) -> str:
        return "deadlock"


# --------------------------------------------------------------------------------------------
# AST: queries


class QueryAST:
    """Base of the query classes.  Compared structurally (``==`` uses :meth:`key`)."""

    kind = ""

    def key(self) -> tuple:
        raise NotImplementedError

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        raise NotImplementedError

    def __eq__(self, other: object) -> bool:
        return isinstance(other, QueryAST) and self.key() == other.key()

    def __hash__(self) -> int:
        return hash(self.key())

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self})"


def _k(e: Any) -> Any:
    return None if e is None else e.key()


@dataclass(frozen=True, eq=False, repr=False)
class Reach(QueryAST):
    """``E<> p``."""

    p: BoolExpr
    kind = "E<>"

    def key(self) -> tuple:
        return ("E<>", self.p.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"E<> {self.p}"


@dataclass(frozen=True, eq=False, repr=False)
class Invariant(QueryAST):
    """``A[] p``."""

    p: BoolExpr
    kind = "A[]"

    def key(self) -> tuple:
        return ("A[]", self.p.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"A[] {self.p}"


@dataclass(frozen=True, eq=False, repr=False)
class PossiblyAlways(QueryAST):
    """``E[] p``."""

    p: BoolExpr
    kind = "E[]"

    def key(self) -> tuple:
        return ("E[]", self.p.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"E[] {self.p}"


@dataclass(frozen=True, eq=False, repr=False)
class Eventually(QueryAST):
    """``A<> p``."""

    p: BoolExpr
    kind = "A<>"

    def key(self) -> tuple:
        return ("A<>", self.p.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"A<> {self.p}"


def _paren(e: Expr) -> str:
    s = str(e)
    return f"({s})" if isinstance(e, (And, Or)) and len(e.args) > 1 else s


@dataclass(frozen=True, eq=False, repr=False)
class LeadsTo(QueryAST):
    """``p --> q`` (``within`` None) or ``p --> q within D`` (bounded response)."""

    p: BoolExpr
    q: BoolExpr
    within: IntExpr | None = None
    kind = "-->"

    def key(self) -> tuple:
        return ("-->", self.p.key(), self.q.key(), _k(self.within))

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p, self.q)

    def __str__(self) -> str:
        w = "" if self.within is None else f" within {self.within}"
        return f"{_paren(self.p)} --> {_paren(self.q)}{w}"


@dataclass(frozen=True, eq=False, repr=False)
class Sup(QueryAST):
    """``sup{p}: e``: ``e`` a :class:`~tafsm.expr.ClockRef` or an integer expression."""

    p: BoolExpr
    e: IntExpr | ClockRef
    kind = "sup"

    def key(self) -> tuple:
        return ("sup", self.p.key(), self.e.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"sup{{{self.p}}}: {self.e}"


@dataclass(frozen=True, eq=False, repr=False)
class Inf(QueryAST):
    """``inf{p}: e``."""

    p: BoolExpr
    e: IntExpr | ClockRef
    kind = "inf"

    def key(self) -> tuple:
        return ("inf", self.p.key(), self.e.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"inf{{{self.p}}}: {self.e}"


# --------------------------------------------------------------------------------------------
# tokens

_TOKEN = re.compile(
    r"""
    (?P<ws>\s+)
  | (?P<num>\d+)
  | (?P<id>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>-->|<=|>=|==|!=|&&|\|\||[-+*/%<>!()\[\]{}:,.])
    """,
    re.VERBOSE,
)
_QUANT = re.compile(r"\s*(E<>|A\[\]|E\[\]|A<>)")
_KEYWORDS = {"and", "or", "not", "imply", "true", "false", "deadlock", "forall", "exists", "sum",
             "int", "within"}


@dataclass(frozen=True)
class _Tok:
    kind: str  # num | id | op | end
    text: str
    col: int  # 1-based


def _tokenize(text: str, start: int) -> list[_Tok]:
    out: list[_Tok] = []
    pos = start
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise QuerySyntaxError(f"unexpected character {text[pos]!r}", text, pos + 1)
        kind = m.lastgroup
        if kind != "ws":
            out.append(_Tok(kind, m.group(), pos + 1))  # type: ignore[arg-type]
        pos = m.end()
    out.append(_Tok("end", "", len(text) + 1))
    return out


# --------------------------------------------------------------------------------------------
# typed values during parsing


@dataclass(frozen=True)
class _Clock:
    """A clock term ``x - y + off`` (``y`` may be None)."""

    x: str
    y: str | None
    off: IntExpr


@dataclass(frozen=True)
class _Array:
    ref: Ref
    values: tuple[int, ...] | None  # constant arrays: the cells


@dataclass(frozen=True)
class _Proc:
    name: str


@dataclass(frozen=True)
class _Tmpl:
    name: str


def _fold(op: str, a: IntExpr, b: IntExpr) -> IntExpr:
    if isinstance(a, IntConst) and isinstance(b, IntConst):
        x, y = a.value, b.value
        if op == "+":
            return IntConst(x + y)
        if op == "-":
            return IntConst(x - y)
        if op == "*":
            return IntConst(x * y)
        if y == 0:
            raise ZeroDivisionError
        return IntConst(c_arith(op, x, y))
    if op in "+-" and isinstance(b, IntConst) and b.value == 0:
        return a
    if op == "+" and isinstance(a, IntConst) and a.value == 0:
        return b
    return BinOp(op, a, b)


def _neg(a: IntExpr) -> IntExpr:
    if isinstance(a, IntConst):
        return IntConst(-a.value)
    if isinstance(a, Neg):
        return a.arg
    return Neg(a)


_CMP_FN: dict[str, Callable[[int, int], bool]] = {
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    ">=": lambda a, b: a >= b,
    ">": lambda a, b: a > b,
}
_FLIP = {"<": ">", "<=": ">=", "==": "==", "!=": "!=", ">=": "<=", ">": "<"}


def _and(parts: Sequence[BoolExpr]) -> BoolExpr:
    keep = []
    for p in parts:
        if isinstance(p, BoolConst):
            if not p.value:
                return FALSE
            continue
        keep.append(p)
    if not keep:
        return TRUE
    return keep[0] if len(keep) == 1 else And(*keep)


def _or(parts: Sequence[BoolExpr]) -> BoolExpr:
    keep = []
    for p in parts:
        if isinstance(p, BoolConst):
            if p.value:
                return TRUE
            continue
        keep.append(p)
    if not keep:
        return FALSE
    return keep[0] if len(keep) == 1 else Or(*keep)


def _not(p: BoolExpr) -> BoolExpr:
    if isinstance(p, BoolConst):
        return FALSE if p.value else TRUE
    return Not(p)


def const_value(network: Network, name: str) -> int | tuple[int, ...]:
    """Value of a constant named as in the query AST (``"K"`` or ``"P.K"``)."""
    for c in network.consts:
        if c.name == name:
            return c.value
    if "." in name:
        pname, local = name.split(".", 1)
        try:
            p = network.process(pname)
        except KeyError:
            raise KeyError(name) from None
        for c in network.template(p.template).consts:
            if c.name == local:
                return c.value
    raise KeyError(name)


class _Parser:
    def __init__(self, text: str, network: Network, start: int = 0):
        self.text = text
        self.net = network
        self.toks = _tokenize(text, start)
        self.i = 0
        self.env: dict[str, int] = {}
        self.templates = {t.name: t for t in network.templates}
        self.procs = {p.name: p for p in network.processes}

    # ---- token helpers --------------------------------------------------------------------
    @property
    def tok(self) -> _Tok:
        return self.toks[self.i]

    def err(self, msg: str, tok: _Tok | None = None) -> QuerySyntaxError:
        t = tok or self.tok
        return QuerySyntaxError(msg, self.text, t.col)

    def at(self, *texts: str) -> bool:
        t = self.tok
        return t.kind in ("op", "id") and t.text in texts

    def take(self) -> _Tok:
        t = self.tok
        self.i += 1
        return t

    def expect(self, text: str) -> _Tok:
        if not self.at(text):
            got = self.tok.text or "end of query"
            raise self.err(f"expected '{text}', got '{got}'")
        return self.take()

    def expect_end(self) -> None:
        if self.tok.kind != "end":
            raise self.err(f"unexpected '{self.tok.text}'")

    # ---- coercions ------------------------------------------------------------------------
    def as_bool(self, v: Any, tok: _Tok) -> BoolExpr:
        if isinstance(v, BoolExpr):
            return v
        if isinstance(v, IntExpr):
            if isinstance(v, IntConst):
                return TRUE if v.value != 0 else FALSE
            return Cmp("!=", v, IntConst(0))
        raise self.err(f"{self.describe(v)} is not a condition", tok)

    def as_int(self, v: Any, tok: _Tok) -> IntExpr:
        if isinstance(v, IntExpr):
            return v
        raise self.err(f"{self.describe(v)} is not an integer expression", tok)

    def describe(self, v: Any) -> str:
        if isinstance(v, _Clock):
            return f"the clock term '{self.clock_text(v)}'"
        if isinstance(v, _Array):
            return f"the array '{v.ref.name}' (index it)"
        if isinstance(v, _Proc):
            return f"the process '{v.name}' (write {v.name}.location)"
        if isinstance(v, _Tmpl):
            return f"the template '{v.name}' (write {v.name}(i).location)"
        if isinstance(v, BoolExpr):
            return f"the condition '{v}'"
        return f"'{v}'"

    @staticmethod
    def clock_text(c: _Clock) -> str:
        s = c.x if c.y is None else f"{c.x} - {c.y}"
        if not (isinstance(c.off, IntConst) and c.off.value == 0):
            s += f" + {c.off}"
        return s

    def const_eval(self, e: IntExpr, tok: _Tok) -> int:
        if isinstance(e, IntConst):
            return e.value
        if isinstance(e, Ref) and e.kind == "const":
            v = const_value(self.net, e.name)
            if isinstance(v, int):
                return v
        if isinstance(e, BinOp):
            a = self.const_eval(e.left, tok)
            b = self.const_eval(e.right, tok)
            try:
                r = _fold(e.op, IntConst(a), IntConst(b))
            except ZeroDivisionError:
                raise self.err("division by zero", tok) from None
            assert isinstance(r, IntConst)
            return r.value
        if isinstance(e, Neg):
            return -self.const_eval(e.arg, tok)
        if isinstance(e, Index) and e.base.kind == "const":
            arr = const_value(self.net, e.base.name)
            i = self.const_eval(e.index, tok)
            if isinstance(arr, tuple) and 0 <= i < len(arr):
                return arr[i]
        raise self.err(f"'{e}' is not a constant expression", tok)

    # ---- queries --------------------------------------------------------------------------
    def formula(self) -> BoolExpr:
        tok = self.tok
        return self.as_bool(self.expr_lowest(), tok)

    def expr_lowest(self) -> Any:
        return self.imply()

    def imply(self) -> Any:
        tok = self.tok
        left = self.or_kw()
        if self.at("imply"):
            t2 = self.take()
            a = self.as_bool(left, tok)
            tok_r = self.tok
            b = self.as_bool(self.imply(), tok_r)
            del t2
            return _or([_not(a), b])
        return left

    def _nary(self, sub: Callable[[], Any], ops: tuple[str, ...], comb: Callable) -> Any:
        tok = self.tok
        left = sub()
        if not self.at(*ops):
            return left
        parts = [self.as_bool(left, tok)]
        while self.at(*ops):
            self.take()
            t = self.tok
            parts.append(self.as_bool(sub(), t))
        return comb(parts)

    def or_kw(self) -> Any:
        return self._nary(self.and_kw, ("or",), _or)

    def and_kw(self) -> Any:
        return self._nary(self.not_kw, ("and",), _and)

    def not_kw(self) -> Any:
        if self.at("not"):
            self.take()
            t = self.tok
            return _not(self.as_bool(self.not_kw(), t))
        return self.lor()

    def lor(self) -> Any:
        return self._nary(self.land, ("||",), _or)

    def land(self) -> Any:
        return self._nary(self.equality, ("&&",), _and)

    def equality(self) -> Any:
        tok = self.tok
        left = self.relational()
        if self.at("==", "!="):
            op = self.take().text
            right = self.relational()
            r = self.compare(op, left, right, tok)
            if self.at("==", "!="):
                raise self.err("chained comparison: use && between comparisons")
            return r
        return left

    def relational(self) -> Any:
        tok = self.tok
        left = self.additive()
        if self.at("<", "<=", ">", ">="):
            op = self.take().text
            right = self.additive()
            r = self.compare(op, left, right, tok)
            if self.at("<", "<=", ">", ">="):
                raise self.err("chained comparison: write 'a < b && b < c'")
            return r
        return left

    def compare(self, op: str, a: Any, b: Any, tok: _Tok) -> BoolExpr:
        if isinstance(a, BoolExpr) or isinstance(b, BoolExpr):
            raise self.err("a condition cannot be compared (use && / || / imply)", tok)
        if isinstance(a, _Clock) or isinstance(b, _Clock):
            if not isinstance(a, _Clock):
                a, b, op = b, a, _FLIP[op]
            assert isinstance(a, _Clock)
            if isinstance(b, _Clock):
                if a.y is not None or b.y is not None:
                    raise self.err("a clock difference can only be compared with an integer", tok)
                x, y = a.x, b.x
                bound = _fold("-", b.off, a.off)
            else:
                x, y = a.x, a.y
                bound = _fold("-", self.as_int(b, tok), a.off)
            if x == y:
                raise self.err(f"'{x} - {x}' compares a clock with itself", tok)
            if op == "!=":
                return Not(ClockConstraint(ClockRef(x), ClockRef(y) if y else None, "==", bound))
            return ClockConstraint(ClockRef(x), ClockRef(y) if y else None, op, bound)
        ia = self.as_int(a, tok)
        ib = self.as_int(b, tok)
        if isinstance(ia, IntConst) and isinstance(ib, IntConst):
            return TRUE if _CMP_FN[op](ia.value, ib.value) else FALSE
        return Cmp(op, ia, ib)

    def additive(self) -> Any:
        tok = self.tok
        left = self.multiplicative()
        while self.at("+", "-"):
            ot = self.take()
            rt = self.tok
            right = self.multiplicative()
            left = self.arith(ot.text, left, right, tok, rt, ot)
        return left

    def multiplicative(self) -> Any:
        tok = self.tok
        left = self.unary()
        while self.at("*", "/", "%"):
            ot = self.take()
            rt = self.tok
            right = self.unary()
            left = self.arith(ot.text, left, right, tok, rt, ot)
        return left

    def arith(self, op: str, a: Any, b: Any, ta: _Tok, tb: _Tok, ot: _Tok) -> Any:
        if isinstance(a, _Clock) or isinstance(b, _Clock):
            if op == "+":
                if isinstance(b, _Clock) and not isinstance(a, _Clock):
                    a, b, ta, tb = b, a, tb, ta
                if isinstance(b, _Clock):
                    raise self.err("clocks cannot be added", tb)
                assert isinstance(a, _Clock)
                return _Clock(a.x, a.y, _fold("+", a.off, self.as_int(b, tb)))
            if op == "-":
                if not isinstance(a, _Clock):
                    raise self.err("a clock cannot be subtracted from an integer", tb)
                if isinstance(b, _Clock):
                    if a.y is not None or b.y is not None:
                        raise self.err("only two clocks can be subtracted ('x - y')", tb)
                    return _Clock(a.x, b.x, _fold("-", a.off, b.off))
                return _Clock(a.x, a.y, _fold("-", a.off, self.as_int(b, tb)))
            raise self.err(f"clocks cannot be used with '{op}'", ot)
        ia = self.as_int(a, ta)
        ib = self.as_int(b, tb)
        try:
            return _fold(op, ia, ib)
        except ZeroDivisionError:
            raise self.err("division by zero", tb) from None

    def unary(self) -> Any:
        if self.at("-"):
            self.take()
            t = self.tok
            v = self.unary()
            if isinstance(v, _Clock):
                raise self.err("a clock cannot be negated", t)
            return _neg(self.as_int(v, t))
        if self.at("+"):
            self.take()
            t = self.tok
            return self.as_int(self.unary(), t)
        if self.at("!"):
            self.take()
            t = self.tok
            return _not(self.as_bool(self.unary(), t))
        return self.postfix()

    def postfix(self) -> Any:
        v = self.primary()
        while True:
            if self.at("["):
                t = self.take()
                if not isinstance(v, _Array):
                    raise self.err(f"{self.describe(v)} cannot be indexed", t)
                it = self.tok
                idx = self.as_int(self.expr_lowest(), it)
                self.expect("]")
                if v.values is not None and isinstance(idx, IntConst):
                    if not 0 <= idx.value < len(v.values):
                        raise self.err(f"index {idx.value} out of bounds for "
                                       f"{v.ref.name}[{len(v.values)}]", it)
                    v = IntConst(v.values[idx.value])
                else:
                    v = Index(v.ref, idx)
            elif self.at("."):
                t = self.take()
                if not isinstance(v, _Proc):
                    raise self.err(f"'.' after {self.describe(v)}: only a process has members", t)
                nt = self.tok
                if nt.kind != "id":
                    raise self.err("expected a location or variable name after '.'")
                self.take()
                v = self.member(v.name, nt)
            elif self.at("(") and isinstance(v, _Tmpl):
                t = self.take()
                args = []
                if not self.at(")"):
                    while True:
                        at = self.tok
                        args.append(self.const_eval(self.as_int(self.additive(), at), at))
                        if not self.at(","):
                            break
                        self.take()
                self.expect(")")
                cands = [p for p in self.net.processes
                         if p.template == v.name and tuple(p.args) == tuple(args)]
                if not cands:
                    a = ", ".join(map(str, args))
                    raise self.err(f"no process instantiates template {v.name}({a})", t)
                v = _Proc(cands[0].name)
            else:
                return v

    def member(self, pname: str, nt: _Tok) -> Any:
        name = nt.text
        proc = self.procs[pname]
        t: Template = self.templates[proc.template]
        if any(loc.name == name for loc in t.locations):
            return LocAtom(pname, name)
        for a, val in zip(t.args, proc.args):
            if a.name == name:
                return IntConst(val)
        if any(c.name == name for c in t.clocks):
            return _Clock(f"{pname}.{name}", None, IntConst(0))
        for d in t.ints:
            if d.name == name:
                r = Ref(f"{pname}.{name}", "int")
                return _Array(r, None) if d.size is not None else r
        for k in t.consts:
            if k.name == name:
                r = Ref(f"{pname}.{name}", "const")
                return _Array(r, tuple(k.value)) if not isinstance(k.value, int) else r
        cands = [loc.name for loc in t.locations] + [a.name for a in t.args]
        cands += [d.name for d in (*t.clocks, *t.ints, *t.consts)]
        close = difflib.get_close_matches(name, cands, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise self.err(f"process {pname} (template {t.name}) has no location or variable "
                       f"'{name}'{hint}", nt)

    def primary(self) -> Any:
        t = self.tok
        if t.kind == "num":
            self.take()
            return IntConst(int(t.text))
        if t.kind == "op" and t.text == "(":
            self.take()
            v = self.expr_lowest()
            self.expect(")")
            return v
        if t.kind == "id":
            if t.text == "true":
                self.take()
                return TRUE
            if t.text == "false":
                self.take()
                return FALSE
            if t.text == "deadlock":
                self.take()
                return Deadlock()
            if t.text in ("forall", "exists", "sum"):
                return self.quantifier()
            if t.text in _KEYWORDS:
                raise self.err(f"unexpected keyword '{t.text}'")
            self.take()
            return self.name(t)
        if t.kind == "end":
            raise self.err("unexpected end of query")
        raise self.err(f"unexpected '{t.text}'")

    def name(self, t: _Tok) -> Any:
        n = t.text
        if n in self.env:
            return IntConst(self.env[n])
        if n in self.procs:
            return _Proc(n)
        net = self.net
        for c in net.clocks:
            if c.name == n:
                return _Clock(n, None, IntConst(0))
        for d in net.ints:
            if d.name == n:
                r = Ref(n, "int")
                return _Array(r, None) if d.size is not None else r
        for k in net.consts:
            if k.name == n:
                r = Ref(n, "const")
                return _Array(r, tuple(k.value)) if not isinstance(k.value, int) else r
        for p in net.params:
            if p.name == n:
                return Ref(n, "param")
        if n in self.templates:
            return _Tmpl(n)
        cands = list(self.procs) + [d.name for d in (*net.clocks, *net.ints, *net.consts,
                                                      *net.params)] + list(self.env)
        close = difflib.get_close_matches(n, cands, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise self.err(f"unknown name '{n}'{hint}", t)

    def quantifier(self) -> Any:
        qt = self.take()
        self.expect("(")
        vt = self.tok
        if vt.kind != "id" or vt.text in _KEYWORDS:
            raise self.err("expected a variable name")
        self.take()
        self.expect(":")
        self.expect("int")
        self.expect("[")
        lt = self.tok
        lo = self.const_eval(self.as_int(self.additive(), lt), lt)
        self.expect(",")
        ht = self.tok
        hi = self.const_eval(self.as_int(self.additive(), ht), ht)
        self.expect("]")
        self.expect(")")
        var = vt.text
        start = self.i
        saved = self.env.get(var)
        had = var in self.env
        parts: list[Any] = []
        end = None
        bt = self.tok
        values = list(range(lo, hi + 1))
        try:
            for v in values:
                self.i = start
                self.env[var] = v
                parts.append(self.additive() if qt.text == "sum" else self.expr_lowest())
                end = self.i
        finally:
            if had:
                self.env[var] = saved  # type: ignore[assignment]
            else:
                self.env.pop(var, None)
        if end is None:  # empty range: parse the body once, to skip it
            self.env[var] = lo
            try:
                self.i = start
                self.additive() if qt.text == "sum" else self.expr_lowest()
            finally:
                if had:
                    self.env[var] = saved  # type: ignore[assignment]
                else:
                    self.env.pop(var, None)
            end = self.i
        self.i = end
        if qt.text == "sum":
            acc: IntExpr = IntConst(0)
            for p in parts:
                acc = _fold("+", acc, self.as_int(p, bt))
            return acc
        bools = [self.as_bool(p, bt) for p in parts]
        return _and(bools) if qt.text == "forall" else _or(bools)

    # ---- top level ----------------------------------------------------------------------
    def query(self) -> QueryAST:
        t = self.tok
        if t.kind == "id" and t.text in ("sup", "inf"):
            self.take()
            p: BoolExpr = TRUE
            if self.at("{"):
                self.take()
                p = self.formula()
                self.expect("}")
            self.expect(":")
            et = self.tok
            e = self.expr_lowest()
            if self.at(","):
                raise self.err("only one expression per sup/inf query is supported")
            self.expect_end()
            if isinstance(e, _Clock):
                if e.y is not None or not (isinstance(e.off, IntConst) and e.off.value == 0):
                    raise self.err("sup/inf takes a clock or an integer expression", et)
                target: IntExpr | ClockRef = ClockRef(e.x)
            else:
                target = self.as_int(e, et)
            return Sup(p, target) if t.text == "sup" else Inf(p, target)
        p = self.formula()
        if self.at("-->"):
            self.take()
            q = self.formula()
            within = None
            if self.at("within"):
                self.take()
                wt = self.tok
                within = self.as_int(self.additive(), wt)
                for node in walk(within):
                    if isinstance(node, Ref) and node.kind == "int":
                        raise self.err("the 'within' bound must be a constant expression over "
                                       "constants and parameters", wt)
            self.expect_end()
            return LeadsTo(p, q, within)
        self.expect_end()
        raise QuerySyntaxError("a query needs a path quantifier (E<>, A[], E[], A<>), '-->', "
                               "sup or inf", self.text, t.col)


def parse_query(text: str, network: Network) -> QueryAST:
    """Parse an UPPAAL-style query against ``network``.

    Raises :class:`QuerySyntaxError` (a :class:`tafsm.errors.ModelError`) naming the column.

    >>> from tafsm.missions import get_model
    >>> print(parse_query("A[] (Mission.Transient imply Mission.t2 <= u2)", get_model("vtxo")))
    A[] !Mission.Transient || Mission.t2 <= u2
    >>> parse_query("E<> Mission.Nowhere", get_model("vtxo"))
    Traceback (most recent call last):
    ...
    verification.queries.QuerySyntaxError: query 'E<> Mission.Nowhere': column 13: process Mission (template VTXO) has no location or variable 'Nowhere'
    """
    m = _QUANT.match(text)
    if m is not None:
        ps = _Parser(text, network, m.end())
        p = ps.formula()
        ps.expect_end()
        quant = m.group(1)
        cls = {"E<>": Reach, "A[]": Invariant, "E[]": PossiblyAlways, "A<>": Eventually}[quant]
        return cls(p)  # type: ignore[abstract]
    return _Parser(text, network).query()


def parse_formula(text: str, network: Network) -> BoolExpr:
    """Parse a state formula alone (``P.loc && x < 3``)."""
    ps = _Parser(text, network)
    p = ps.formula()
    ps.expect_end()
    return p


_ANNOT = re.compile(r"//\s*@id\s+(?P<id>\S+)(?P<rest>.*)$")


def load_query_file(path: str) -> list[Query]:
    """Read a ``.q`` file: one query per line, ``//`` comments.

    An annotation line ``// @id NAME [expected=holds|fails] [kind=KIND] [description...]``
    names the query on the next non-comment line.  Queries without an annotation are named
    ``Q<line>`` and have no expectation.  (Formulas are parsed later, against a model.)
    """
    out: list[Query] = []
    pending: dict[str, Any] | None = None
    with open(path, encoding="utf-8") as fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.strip()
            if not line:
                continue
            m = _ANNOT.match(line)
            if m is not None:
                pending = {"id": m.group("id"), "expected": None, "kind": "", "description": ""}
                desc = []
                for word in m.group("rest").split():
                    if word.startswith("expected="):
                        val = word.split("=", 1)[1]
                        if val not in ("holds", "fails", "none"):
                            raise ModelError(f"line {lineno}: expected= must be holds or fails",
                                             f"query file {path}")
                        pending["expected"] = None if val == "none" else val
                    elif word.startswith("kind="):
                        pending["kind"] = word.split("=", 1)[1]
                    else:
                        desc.append(word)
                pending["description"] = " ".join(desc)
                continue
            if line.startswith("//"):
                continue
            if "//" in line:
                line = line.split("//", 1)[0].strip()
            if pending is None:
                pending = {"id": f"Q{lineno}", "expected": None, "kind": "", "description": ""}
            out.append(Query(pending["id"], line, pending["expected"], pending["description"],
                             pending["kind"]))
            pending = None
    return out


# --------------------------------------------------------------------------------------------
# compiled state formulas

DiscreteFn = Callable[[Sequence[int], Sequence[int]], bool]
IntFn = Callable[[Sequence[int]], int]


def query_resolver(system: System) -> Callable[[str], tuple[str, object]]:
    """Name resolution for query ASTs (qualified names), in the shape ``System.compile_int``
    expects: ``("value", v)`` for constants and parameters, ``("slot", (offset, decl))`` for
    integer variables."""
    net = system.network

    def resolve(name: str) -> tuple[str, object]:
        if name in system.var_slots:
            return ("slot", system.var_slots[name])
        if name in system.params:
            return ("value", system.params[name])
        try:
            return ("value", const_value(net, name))
        except KeyError:
            pass
        raise ModelError(f"unknown name '{name}' in a query", f"network {net.name}")

    return resolve


def int_range(e: IntExpr, resolve: Callable[[str], tuple[str, object]]) -> tuple[int, int]:
    """Interval ``[lo, hi]`` of an integer expression when every variable ranges over its
    declared range (constants and parameters at their values); an over-approximation by the
    shared analysis :func:`tafsm.expressions.intervals.interval`."""

    def bounds(name: str, idx: Interval | None) -> Interval:
        kind, what = resolve(name)
        if kind == "slot":
            decl = what[1]  # type: ignore[index]
            return decl.lo, decl.hi
        if kind == "value" and isinstance(what, int):
            return what, what
        if kind == "value":
            return select([(x, x) for x in what], idx or TOP)  # type: ignore[union-attr]
        raise ModelError(f"'{name}' cannot be used as an integer")

    lo, hi = interval(e, bounds)
    # every leaf is bounded: an unbounded end comes only from an operation that always raises
    # (a divisor that is exactly 0), where any interval is sound
    return (0 if lo is None else lo), (0 if hi is None else hi)


@dataclass(frozen=True)
class ClockAtom:
    """``x_xi - x_yi op bound(vals)`` (``yi = 0``: a single clock); ``lo``/``hi`` bound the
    bound over all discrete states."""

    xi: int
    yi: int
    op: str
    bound: IntFn
    lo: int
    hi: int
    text: str

    def constraints(self, vals: Sequence[int]) -> list[Constraint]:
        return atom_constraints(self.xi, self.yi, self.op, self.bound(vals))


@dataclass(frozen=True)
class Term:
    """One conjunction of the DNF (see the module docstring)."""

    discrete: tuple[DiscreteFn, ...]
    clocks: tuple[ClockAtom, ...]
    deadlock: bool | None

    def holds_discrete(self, locs: Sequence[int], vals: Sequence[int]) -> bool:
        for f in self.discrete:
            if not f(locs, vals):
                return False
        return True


_TRUE_TERM = Term((), (), None)
_MAX_TERMS = 4096


def _conj(a: Term, b: Term) -> Term | None:
    if a.deadlock is not None and b.deadlock is not None and a.deadlock != b.deadlock:
        return None
    dl = a.deadlock if a.deadlock is not None else b.deadlock
    return Term(a.discrete + b.discrete, a.clocks + b.clocks, dl)


class StateFormula:
    """A state formula compiled for one :class:`~tafsm.semantics.System` (see the module
    docstring for the DNF shape)."""

    def __init__(self, expr: BoolExpr, system: System, terms: tuple[Term, ...]):
        self.expr = expr
        self.system = system
        self.terms = terms
        self.has_clocks = any(t.clocks for t in terms)
        self.has_deadlock = any(t.deadlock is not None for t in terms)
        self.has_diagonal = any(a.yi != 0 and a.xi != 0 for t in terms for a in t.clocks)
        #: True when the formula depends on the discrete state only.
        self.is_discrete = not self.has_clocks and not self.has_deadlock

    def holds_discrete(self, state: tuple[Sequence[int], Sequence[int]]) -> bool:
        """Truth on a discrete state (only for :attr:`is_discrete` formulas)."""
        locs, vals = state
        for t in self.terms:
            if t.holds_discrete(locs, vals):
                return True
        return False

    def applicable(self, state: tuple[Sequence[int], Sequence[int]]) -> list[Term]:
        """The terms whose discrete predicates hold in ``state``."""
        locs, vals = state
        return [t for t in self.terms if t.holds_discrete(locs, vals)]

    def zone_terms(self, state: tuple[Sequence[int], Sequence[int]]
                   ) -> list[tuple[list[Constraint], bool | None]]:
        """``(constraints, deadlock)`` for each applicable term; an empty list is ``false``."""
        locs, vals = state
        out = []
        for t in self.terms:
            if t.holds_discrete(locs, vals):
                cons: list[Constraint] = []
                for a in t.clocks:
                    cons.extend(a.constraints(vals))
                out.append((cons, t.deadlock))
        return out

    def clock_constants(self) -> tuple[dict[int, int], dict[int, int]]:
        """Largest constant each clock is compared with from below (``L``) and from above
        (``U``), over every discrete state (for LU bounds).  Diagonal atoms are left out
        (see :attr:`has_diagonal`)."""
        low: dict[int, int] = {}
        up: dict[int, int] = {}
        for t in self.terms:
            for a in t.clocks:
                if a.xi != 0 and a.yi != 0:
                    continue
                if a.yi == 0:  # x op c
                    x, c_hi = a.xi, a.hi
                    if a.op in (">", ">="):
                        low[x] = max(low.get(x, -1), c_hi)
                    elif a.op in ("<", "<="):
                        up[x] = max(up.get(x, -1), c_hi)
                    else:
                        low[x] = max(low.get(x, -1), c_hi)
                        up[x] = max(up.get(x, -1), c_hi)
                else:  # 0 - y op c, i.e. y op' -c
                    y, c_hi = a.yi, -a.lo
                    if a.op in ("<", "<="):
                        low[y] = max(low.get(y, -1), c_hi)
                    elif a.op in (">", ">="):
                        up[y] = max(up.get(y, -1), c_hi)
                    else:
                        low[y] = max(low.get(y, -1), c_hi)
                        up[y] = max(up.get(y, -1), c_hi)
        return low, up

    def __str__(self) -> str:
        return str(self.expr)


def _has_clock_or_deadlock(e: Expr) -> bool:
    for node in walk(e):
        if isinstance(node, (ClockConstraint, Deadlock)):
            return True
    return False


def compile_formula(expr: BoolExpr, system: System) -> StateFormula:
    """Compile a parsed state formula for ``system`` (one parameter valuation).

    >>> from tafsm.models import fischer
    >>> net = fischer.build(n=2, k=2)
    >>> s = System(net)
    >>> f = compile_formula(parse_formula("P1.req && P1.x > 1 || P2.cs", net), s)
    >>> len(f.terms), f.is_discrete
    (2, False)
    >>> f.zone_terms(s.initial())
    []
    """
    resolve = query_resolver(system)
    pidx = {p.name: i for i, p in enumerate(system.processes)}

    def loc_index(e: LocAtom) -> tuple[int, int]:
        pi = pidx[e.process]
        try:
            return pi, system.processes[pi].location_names.index(e.location)
        except ValueError:
            raise ModelError(f"no location {e.location}", f"process {e.process}") from None

    def lit_discrete(e: BoolExpr, pos: bool = True) -> DiscreteFn:
        """A clock-free condition (``pos``) or its negation, as ``f(locs, vals)``."""
        if isinstance(e, BoolConst):
            v = e.value == pos
            return lambda locs, vals: v
        if isinstance(e, LocAtom):
            pi, li = loc_index(e)
            if pos:
                return lambda locs, vals: locs[pi] == li
            return lambda locs, vals: locs[pi] != li
        if isinstance(e, Cmp):
            op = e.op if pos else NEGATE[e.op]
            f = system.compile_bool(Cmp(op, e.left, e.right), resolve)
            return lambda locs, vals: f(vals)
        if isinstance(e, Not):
            return lit_discrete(e.arg, not pos)
        if isinstance(e, (And, Or)):
            conj = isinstance(e, And) == pos
            locs_only = all(isinstance(a, LocAtom) for a in e.args)
            if locs_only:
                pairs = tuple(loc_index(a) for a in e.args)  # type: ignore[arg-type]
                if conj and pos:
                    def all_at(locs, vals):
                        for p, l in pairs:
                            if locs[p] != l:
                                return False
                        return True
                    return all_at
                if not conj and not pos:  # !(a && b): some process elsewhere
                    def some_away(locs, vals):
                        for p, l in pairs:
                            if locs[p] != l:
                                return True
                        return False
                    return some_away
                if not conj and pos:
                    def some_at(locs, vals):
                        for p, l in pairs:
                            if locs[p] == l:
                                return True
                        return False
                    return some_at

                def none_at(locs, vals):
                    for p, l in pairs:
                        if locs[p] == l:
                            return False
                    return True
                return none_at
            fs = tuple(lit_discrete(a, pos) for a in e.args)
            if conj:
                def all_of(locs, vals):
                    for f in fs:
                        if not f(locs, vals):
                            return False
                    return True
                return all_of

            def any_of(locs, vals):
                for f in fs:
                    if f(locs, vals):
                        return True
                return False
            return any_of
        raise ModelError(f"cannot compile condition {e!r}")

    def clock_atom(c: ClockConstraint, op: str) -> ClockAtom:
        try:
            xi = system.clock_index[c.x.name]
            yi = system.clock_index[c.y.name] if c.y is not None else 0
        except KeyError as exc:
            raise ModelError(f"unknown clock {exc.args[0]}", f"network {system.network.name}") \
                from None
        fn = system.compile_int(c.bound, resolve)
        lo, hi = int_range(c.bound, resolve)
        return ClockAtom(xi, yi, op, fn, lo, hi, str(ClockConstraint(c.x, c.y, op, c.bound)))

    def dnf(e: BoolExpr, pos: bool) -> list[Term]:
        if not _has_clock_or_deadlock(e):
            if isinstance(e, BoolConst):
                return [_TRUE_TERM] if e.value == pos else []
            return [Term((lit_discrete(e, pos),), (), None)]
        if isinstance(e, Deadlock):
            return [Term((), (), pos)]
        if isinstance(e, ClockConstraint):
            if pos:
                return [Term((), (clock_atom(e, e.op),), None)]
            if e.op == "==":
                return [Term((), (clock_atom(e, "<"),), None), Term((), (clock_atom(e, ">"),), None)]
            return [Term((), (clock_atom(e, NEGATE[e.op]),), None)]
        if isinstance(e, Not):
            return dnf(e.arg, not pos)
        if isinstance(e, (And, Or)):
            conj = isinstance(e, And) == pos
            if not conj:
                out: list[Term] = []
                for a in e.args:
                    out.extend(dnf(a, pos))
                return out
            acc = [_TRUE_TERM]
            # clock-free arguments first: one discrete literal for all of them
            free = [a for a in e.args if not _has_clock_or_deadlock(a)]
            rest = [a for a in e.args if _has_clock_or_deadlock(a)]
            if free:
                g = (And if isinstance(e, And) else Or)(*free)
                acc = dnf(g, pos)
            for a in rest:
                sub = dnf(a, pos)
                nxt = []
                for t1 in acc:
                    for t2 in sub:
                        t = _conj(t1, t2)
                        if t is not None:
                            nxt.append(t)
                if len(nxt) > _MAX_TERMS:
                    raise ModelError(f"the formula '{expr}' has more than {_MAX_TERMS} terms in "
                                     "disjunctive normal form", "query")
                acc = nxt
            return acc
        raise ModelError(f"cannot compile condition {e!r}", "query")

    return StateFormula(expr, system, tuple(dnf(expr, True)))

