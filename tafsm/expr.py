"""A small typed expression language, built by operator overloading.

Guards, invariants and updates are trees of the classes below.  A user never assembles them by
hand: declarations returned by the DSL (clocks, integers, constants, parameters) overload the
Python operators, in the style of z3py::

    >>> from tafsm.expr import ClockRef, Ref, And
    >>> x = ClockRef("x"); n = Ref("n", "int"); u2 = Ref("u2", "param")
    >>> g = And(x >= u2, n < 8)
    >>> print(g)
    x >= u2 && n < 8
    >>> print(x - ClockRef("y") < 3)
    x - y < 3

Integer arithmetic follows C (and UPPAAL): ``/`` truncates toward zero and ``%`` takes the sign
of the dividend.  Nothing here is ever parsed from a string or ``eval``-ed.

Because ``==`` builds an expression, expression objects are compared structurally with
:func:`same` (or their :meth:`Expr.key`), never with ``==``; using an expression as a Python
truth value raises :class:`TypeError` so that ``if x == 3:`` or ``a < b < c`` cannot silently do
the wrong thing.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Union

__all__ = [
    "Expr",
    "IntExpr",
    "BoolExpr",
    "IntConst",
    "Ref",
    "Index",
    "BinOp",
    "Neg",
    "BoolConst",
    "Cmp",
    "And",
    "Or",
    "Not",
    "Implies",
    "ClockRef",
    "ClockDiff",
    "ClockConstraint",
    "TRUE",
    "FALSE",
    "as_int",
    "as_bool",
    "same",
    "walk",
    "CMP_OPS",
    "FLIP",
    "NEGATE",
]

CMP_OPS = ("<", "<=", "==", "!=", ">=", ">")
#: ``a op b`` is the same as ``b FLIP[op] a``.
FLIP = {"<": ">", "<=": ">=", "==": "==", "!=": "!=", ">=": "<=", ">": "<"}
#: ``not (a op b)`` is ``a NEGATE[op] b``.
NEGATE = {"<": ">=", "<=": ">", "==": "!=", "!=": "==", ">=": "<", ">": "<="}

#: Integer reference kinds.  ``arg`` is a template parameter bound at instantiation.
REF_KINDS = ("int", "const", "param", "arg")

IntLike = Union["IntExpr", int]
BoolLike = Union["BoolExpr", bool]


def as_int(value: object) -> IntExpr:
    """Coerce a Python int (not bool) or an :class:`IntExpr` to an :class:`IntExpr`."""
    if isinstance(value, IntExpr):
        return value
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"expected an integer expression, got {value!r} ({type(value).__name__})")
    return IntConst(value)


def as_bool(value: object) -> BoolExpr:
    """Coerce a Python bool or a :class:`BoolExpr` to a :class:`BoolExpr`."""
    if isinstance(value, BoolExpr):
        return value
    if isinstance(value, bool):
        return TRUE if value else FALSE
    if isinstance(value, (ClockRef, ClockDiff)):
        raise TypeError(f"a clock ({value}) is not a condition: compare it with a bound")
    raise TypeError(f"expected a condition, got {value!r} ({type(value).__name__})")


class Expr:
    """Base of every expression node."""

    __slots__ = ()

    def key(self) -> tuple:
        """A canonical, hashable tuple describing this tree (used for hashing and equality)."""
        raise NotImplementedError

    def children(self) -> tuple[Expr, ...]:
        return ()

    def __bool__(self) -> bool:
        raise TypeError(
            f"the expression '{self}' has no truth value in Python; "
            "combine conditions with And/Or/Not (or & | ~) and compare expressions with same()"
        )

    def __hash__(self) -> int:
        return hash(self.key())

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self})"


def same(a: object, b: object) -> bool:
    """Structural equality of two expressions (``==`` builds an expression instead).

    >>> same(Ref("n", "int") + 1, Ref("n", "int") + 1)
    True
    """
    if isinstance(a, Expr) and isinstance(b, Expr):
        return a.key() == b.key()
    if isinstance(a, ClockDiff) and isinstance(b, ClockDiff):
        return (a.x.name, a.y.name) == (b.x.name, b.y.name)
    if isinstance(a, ClockRef) and isinstance(b, ClockRef):
        return a.name == b.name
    if isinstance(a, (Expr, ClockRef, ClockDiff)) or isinstance(b, (Expr, ClockRef, ClockDiff)):
        return False  # ``==`` on an expression or a clock builds a constraint, not a bool
    return a == b


def walk(e: Expr) -> Iterable[Expr]:
    """Yield ``e`` and every sub-expression, depth first."""
    stack = [e]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(node.children()))


# --------------------------------------------------------------------------------------------
# integers


class IntExpr(Expr):
    """An integer-valued expression."""

    __slots__ = ()
    precedence = 100

    def __add__(self, o: IntLike) -> IntExpr:
        return BinOp("+", self, as_int(o))

    def __radd__(self, o: IntLike) -> IntExpr:
        return BinOp("+", as_int(o), self)

    def __sub__(self, o: IntLike) -> IntExpr:
        return BinOp("-", self, as_int(o))

    def __rsub__(self, o: IntLike) -> IntExpr:
        return BinOp("-", as_int(o), self)

    def __mul__(self, o: IntLike) -> IntExpr:
        return BinOp("*", self, as_int(o))

    def __rmul__(self, o: IntLike) -> IntExpr:
        return BinOp("*", as_int(o), self)

    def __truediv__(self, o: IntLike) -> IntExpr:
        return BinOp("/", self, as_int(o))

    def __rtruediv__(self, o: IntLike) -> IntExpr:
        return BinOp("/", as_int(o), self)

    __floordiv__ = __truediv__
    __rfloordiv__ = __rtruediv__

    def __mod__(self, o: IntLike) -> IntExpr:
        return BinOp("%", self, as_int(o))

    def __rmod__(self, o: IntLike) -> IntExpr:
        return BinOp("%", as_int(o), self)

    def __neg__(self) -> IntExpr:
        return Neg(self)

    def __pos__(self) -> IntExpr:
        return self

    def __lt__(self, o: IntLike) -> BoolExpr:
        return _int_cmp("<", self, o)

    def __le__(self, o: IntLike) -> BoolExpr:
        return _int_cmp("<=", self, o)

    def __gt__(self, o: IntLike) -> BoolExpr:
        return _int_cmp(">", self, o)

    def __ge__(self, o: IntLike) -> BoolExpr:
        return _int_cmp(">=", self, o)

    def __eq__(self, o: IntLike) -> BoolExpr:  # type: ignore[override]
        return _int_cmp("==", self, o)

    def __ne__(self, o: IntLike) -> BoolExpr:  # type: ignore[override]
        return _int_cmp("!=", self, o)

    __hash__ = Expr.__hash__


def _int_cmp(op: str, a: IntExpr, b: object) -> BoolExpr:
    if isinstance(b, (ClockRef, ClockDiff)):
        # ``3 <= x`` arrives here as IntConst.__le__(x) only for IntExpr on the left; flip it.
        return _clock_cmp(FLIP[op], b, a)
    return Cmp(op, a, as_int(b))


class IntConst(IntExpr):
    """An integer literal."""

    __slots__ = ("value",)

    def __init__(self, value: int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"integer literal expected, got {value!r}")
        self.value = value

    def key(self) -> tuple:
        return ("int", self.value)

    def __str__(self) -> str:
        return str(self.value)


class Ref(IntExpr):
    """A named integer: a bounded variable, constant, parameter or template argument.

    ``kind`` is one of ``"int"``, ``"const"``, ``"param"``, ``"arg"``.  Arrays are indexed with
    ``ref[i]``.
    """

    __slots__ = ("name", "kind")

    def __init__(self, name: str, kind: str = "int"):
        if kind not in REF_KINDS:
            raise ValueError(f"unknown reference kind {kind!r} for {name!r}")
        self.name = name
        self.kind = kind

    def __getitem__(self, index: IntLike) -> Index:
        return Index(self, as_int(index))

    def key(self) -> tuple:
        return ("ref", self.kind, self.name)

    def __str__(self) -> str:
        return self.name


class Index(IntExpr):
    """``base[index]`` for an integer array (variable or constant)."""

    __slots__ = ("base", "index")

    def __init__(self, base: Ref, index: IntExpr):
        if not isinstance(base, Ref):
            raise TypeError(f"only a named array can be indexed, not {base}")
        self.base = base
        self.index = as_int(index)

    def children(self) -> tuple[Expr, ...]:
        return (self.base, self.index)

    def key(self) -> tuple:
        return ("index", self.base.key(), self.index.key())

    def __str__(self) -> str:
        return f"{self.base}[{self.index}]"


_BIN_PREC = {"+": 10, "-": 10, "*": 20, "/": 20, "%": 20}


class BinOp(IntExpr):
    """``left op right`` for ``op`` in ``+ - * / %`` (C semantics for ``/`` and ``%``)."""

    __slots__ = ("op", "left", "right")

    def __init__(self, op: str, left: IntExpr, right: IntExpr):
        if op not in _BIN_PREC:
            raise ValueError(f"unknown integer operator {op!r}")
        self.op = op
        self.left = as_int(left)
        self.right = as_int(right)

    @property
    def precedence(self) -> int:  # type: ignore[override]
        return _BIN_PREC[self.op]

    def children(self) -> tuple[Expr, ...]:
        return (self.left, self.right)

    def key(self) -> tuple:
        return ("bin", self.op, self.left.key(), self.right.key())

    def __str__(self) -> str:
        p = self.precedence
        ls = str(self.left)
        if self.left.precedence < p:
            ls = f"({ls})"
        rs = str(self.right)
        if self.right.precedence <= p and not isinstance(self.right, (IntConst, Ref, Index)):
            rs = f"({rs})"
        return f"{ls} {self.op} {rs}"


class Neg(IntExpr):
    """Integer negation."""

    __slots__ = ("arg",)
    precedence = 30

    def __init__(self, arg: IntExpr):
        self.arg = as_int(arg)

    def children(self) -> tuple[Expr, ...]:
        return (self.arg,)

    def key(self) -> tuple:
        return ("neg", self.arg.key())

    def __str__(self) -> str:
        s = str(self.arg)
        paren = self.arg.precedence < 100 or isinstance(self.arg, Neg) or s.startswith("-")
        return f"-({s})" if paren else f"-{s}"


# --------------------------------------------------------------------------------------------
# conditions


class BoolExpr(Expr):
    """A Boolean condition (data comparisons, clock constraints and their combinations)."""

    __slots__ = ()
    precedence = 100

    def __and__(self, o: BoolLike) -> BoolExpr:
        return And(self, o)

    def __rand__(self, o: BoolLike) -> BoolExpr:
        return And(o, self)

    def __or__(self, o: BoolLike) -> BoolExpr:
        return Or(self, o)

    def __ror__(self, o: BoolLike) -> BoolExpr:
        return Or(o, self)

    def __invert__(self) -> BoolExpr:
        return Not(self)


class BoolConst(BoolExpr):
    """``true`` or ``false``."""

    __slots__ = ("value",)

    def __init__(self, value: bool):
        self.value = bool(value)

    def key(self) -> tuple:
        return ("bool", self.value)

    def __str__(self) -> str:
        return "true" if self.value else "false"


TRUE = BoolConst(True)
FALSE = BoolConst(False)


class Cmp(BoolExpr):
    """An integer comparison ``left op right``."""

    __slots__ = ("op", "left", "right")
    precedence = 50

    def __init__(self, op: str, left: IntExpr, right: IntExpr):
        if op not in CMP_OPS:
            raise ValueError(f"unknown comparison {op!r}")
        self.op = op
        self.left = as_int(left)
        self.right = as_int(right)

    def children(self) -> tuple[Expr, ...]:
        return (self.left, self.right)

    def key(self) -> tuple:
        return ("cmp", self.op, self.left.key(), self.right.key())

    def __str__(self) -> str:
        return f"{self.left} {self.op} {self.right}"


class _NAry(BoolExpr):
    __slots__ = ("args",)
    symbol = ""
    tag = ""

    def __init__(self, *args: BoolLike | Iterable[BoolLike]):
        flat: list[BoolExpr] = []
        for a in args:
            if isinstance(a, (list, tuple)):
                flat.extend(as_bool(x) for x in a)
            else:
                flat.append(as_bool(a))
        merged: list[BoolExpr] = []
        for a in flat:  # And(And(a, b), c) is And(a, b, c)
            if type(a) is type(self):
                merged.extend(a.args)  # type: ignore[attr-defined]
            else:
                merged.append(a)
        self.args = tuple(merged)

    def children(self) -> tuple[Expr, ...]:
        return self.args

    def key(self) -> tuple:
        return (self.tag, *(a.key() for a in self.args))

    def __str__(self) -> str:
        if not self.args:
            return "true" if self.tag == "and" else "false"
        parts = []
        for a in self.args:
            s = str(a)
            if a.precedence <= self.precedence and len(self.args) > 1:
                s = f"({s})"
            parts.append(s)
        return f" {self.symbol} ".join(parts)


class And(_NAry):
    """Conjunction.  ``And()`` is true; nested conjunctions are flattened."""

    __slots__ = ()
    symbol = "&&"
    tag = "and"
    precedence = 20


class Or(_NAry):
    """Disjunction (allowed over data only: a guard may not be a disjunction of clock terms)."""

    __slots__ = ()
    symbol = "||"
    tag = "or"
    precedence = 10


class Not(BoolExpr):
    """Negation."""

    __slots__ = ("arg",)
    precedence = 90

    def __init__(self, arg: BoolLike):
        self.arg = as_bool(arg)

    def children(self) -> tuple[Expr, ...]:
        return (self.arg,)

    def key(self) -> tuple:
        return ("not", self.arg.key())

    def __str__(self) -> str:
        s = str(self.arg)
        return f"!{s}" if self.arg.precedence >= 90 else f"!({s})"


def Implies(a: BoolLike, b: BoolLike) -> BoolExpr:
    """``a imply b``, written as ``!a || b``."""
    return Or(Not(a), b)


# --------------------------------------------------------------------------------------------
# clocks


def _clock_cmp(op: str, lhs: ClockRef | ClockDiff, bound: object) -> ClockConstraint:
    if isinstance(bound, (ClockRef, ClockDiff)):
        if isinstance(lhs, ClockRef) and isinstance(bound, ClockRef):
            return ClockConstraint(lhs, bound, op, IntConst(0))
        raise TypeError(f"cannot compare {lhs} with {bound}: write 'x - y ~ c'")
    if op == "!=":
        raise TypeError(f"'{lhs} != {bound}' is a clock disjunction, which guards cannot hold")
    b = as_int(bound)
    if isinstance(lhs, ClockDiff):
        return ClockConstraint(lhs.x, lhs.y, op, b)
    return ClockConstraint(lhs, None, op, b)


class _ClockTerm:
    """A clock or a difference of clocks: comparing it with an integer expression builds a
    :class:`ClockConstraint` (shared by :class:`ClockRef` and :class:`ClockDiff`)."""

    __slots__ = ()

    def __lt__(self, o: object) -> ClockConstraint:
        return _clock_cmp("<", self, o)

    def __le__(self, o: object) -> ClockConstraint:
        return _clock_cmp("<=", self, o)

    def __gt__(self, o: object) -> ClockConstraint:
        return _clock_cmp(">", self, o)

    def __ge__(self, o: object) -> ClockConstraint:
        return _clock_cmp(">=", self, o)

    def __eq__(self, o: object) -> ClockConstraint:  # type: ignore[override]
        return _clock_cmp("==", self, o)

    def __ne__(self, o: object) -> ClockConstraint:  # type: ignore[override]
        return _clock_cmp("!=", self, o)


class ClockRef(_ClockTerm):
    """A clock.  Compare it with an integer expression to get a :class:`ClockConstraint`."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def key(self) -> tuple:
        return ("clock", self.name)

    def __sub__(self, other: ClockRef) -> ClockDiff:
        if not isinstance(other, ClockRef):
            raise TypeError(f"only a clock can be subtracted from clock {self.name}: {other!r}")
        return ClockDiff(self, other)

    def __hash__(self) -> int:
        return hash(self.key())

    def __bool__(self) -> bool:
        raise TypeError(f"clock {self.name} has no truth value")

    def __str__(self) -> str:
        return self.name

    def __repr__(self) -> str:
        return f"ClockRef({self.name!r})"


class ClockDiff(_ClockTerm):
    """``x - y`` for two clocks; compare it with an integer expression."""

    __slots__ = ("x", "y")

    def __init__(self, x: ClockRef, y: ClockRef):
        self.x = x
        self.y = y

    def __hash__(self) -> int:
        return hash(("diff", self.x.name, self.y.name))

    def __bool__(self) -> bool:
        raise TypeError(f"'{self}' has no truth value")

    def __str__(self) -> str:
        return f"{self.x} - {self.y}"


class ClockConstraint(BoolExpr):
    """An atomic clock constraint ``x ~ bound`` or ``x - y ~ bound``.

    ``op`` is one of ``< <= == >= >``; ``bound`` an integer expression over constants,
    parameters, template arguments (and, where the semantics allows, bounded variables).
    """

    __slots__ = ("x", "y", "op", "bound")
    precedence = 50

    def __init__(self, x: ClockRef, y: ClockRef | None, op: str, bound: IntExpr):
        if op not in ("<", "<=", "==", ">=", ">"):
            raise ValueError(f"clock comparison {op!r} is not allowed")
        self.x = x
        self.y = y
        self.op = op
        self.bound = as_int(bound)

    @property
    def is_diagonal(self) -> bool:
        return self.y is not None

    def clocks(self) -> tuple[str, ...]:
        return (self.x.name,) if self.y is None else (self.x.name, self.y.name)

    def children(self) -> tuple[Expr, ...]:
        return (self.bound,)

    def key(self) -> tuple:
        y = self.y.name if self.y is not None else None  # a ClockRef has no truth value
        return ("cc", self.x.name, y, self.op, self.bound.key())

    def __str__(self) -> str:
        lhs = self.x.name if self.y is None else f"{self.x.name} - {self.y.name}"
        return f"{lhs} {self.op} {self.bound}"
