"""The query AST: path quantifiers over state formulas, and the two atoms queries add to the
expression language (:class:`LocAtom` ``P.loc`` and :class:`Deadlock`).

>>> from tafsm.expr import TRUE
>>> print(Reach(LocAtom("P1", "cs"))), print(LeadsTo(LocAtom("P1", "req"), TRUE, None))
E<> P1.cs
P1.req --> true
(None, None)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import ModelError
from ..expr import And, BoolExpr, ClockRef, Expr, IntExpr, Or

__all__ = [
    "QuerySyntaxError",
    "LocAtom",
    "Deadlock",
    "QueryAST",
    "Reach",
    "Invariant",
    "PossiblyAlways",
    "Eventually",
    "LeadsTo",
    "Sup",
    "Inf",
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

    def key(self) -> tuple[Any, ...]:
        return ("loc", self.process, self.location)

    def __str__(self) -> str:
        return f"{self.process}.{self.location}"


class Deadlock(BoolExpr):
    """``deadlock``: no discrete transition is possible now or after any delay."""

    __slots__ = ()

    def key(self) -> tuple[Any, ...]:
        return ("deadlock",)

    def __str__(self) -> str:
        return "deadlock"


# --------------------------------------------------------------------------------------------
# AST: queries


class QueryAST:
    """Base of the query classes.  Compared structurally (``==`` uses :meth:`key`)."""

    kind = ""

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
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

    def key(self) -> tuple[Any, ...]:
        return ("inf", self.p.key(), self.e.key())

    def state_formulas(self) -> tuple[BoolExpr, ...]:
        return (self.p,)

    def __str__(self) -> str:
        return f"inf{{{self.p}}}: {self.e}"
