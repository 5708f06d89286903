r"""Statistical queries on closed-loop runs, in UPPAAL SMC's notation.

``Pr[<= T](<> φ)``: the probability that ``φ`` holds at some instant of ``[0, T]``;
``Pr[<= T]([] ψ)``: that ``ψ`` holds at every instant of ``[0, T]`` (``T`` in the model's time
unit, exact).  Formulas are parsed by a small recursive-descent parser (no ``eval``)::

    φ := φ imply φ | φ || φ | φ && φ | ! φ | ( φ ) | true | false | atom
    atom := P.L                       (process P is in location L)
          | P.v  OP  integer          (a variable of the model)
          | signal  OP  number        (pointing_deg, range_error_m, formation_error_m,
                                       energy_J)
          | event   OP  integer       (how many times an input event was raised so far)
    OP := < | <= | == | != | >= | >     (also: and, or, not)

A run is evaluated on its *observations*: one per phase (locations and variables as in the
phase; ``pointing_deg`` and ``range_error_m`` are the phase's maximum over every control
step, ``energy_J`` the energy spent up to the phase's end, event counts as at the phase's
entry) and one per recorded plant sample (a phase that runs past the bound ``T`` is judged by
its samples up to ``T`` only, so give runs the query's bound as horizon, as
:mod:`~plants.closedloop.campaign` does).  For the usual shapes -- ``<> (… && signal > c)``
and ``[] (… imply signal <= c)`` -- the maximum is the worst case, so the verdict is exact at
the control rate; other uses of a signal are exact at the recorded samples only.

Examples
--------
>>> q = parse_query("Pr[<= 5185000]([] (Mission.Science imply pointing_deg <= 0.18))")
>>> q.kind, q.bound
('box', Fraction(5185000, 1))
>>> parse_query("Pr[<=10](<> Mission.obj >= 2 && accuracy_lost >= 1)").formula
('and', ('cmp', 'var', 'Mission.obj', '>=', 2), ('cmp', 'event', 'accuracy_lost', '>=', 1))
>>> parse_query("Pr[<=10](<> pointing_deg >)")
Traceback (most recent call last):
...
plants.closedloop.errors.QueryError: query column 27: expected a number, found ')'
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from tafsm.exact import parse_frac
from tafsm.ir import Network

from .errors import QueryError

__all__ = ["SIGNAL_NAMES", "Query", "evaluate", "observations", "parse_query"]

#: Plant signals a query may compare.
SIGNAL_NAMES = ("pointing_deg", "range_error_m", "formation_error_m", "energy_J")

_TOKEN = re.compile(r"\s*(?:(?P<num>\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)"
                    r"|(?P<name>[A-Za-z_][A-Za-z_0-9]*(?:\.[A-Za-z_][A-Za-z_0-9]*)?)"
                    r"|(?P<op><=|>=|==|!=|&&|\|\||<>|\[\]|[<>!()\[\]-]))")


@dataclass(frozen=True)
class Query:
    """A parsed query: ``kind`` ``"diamond"`` (``<>``) or ``"box"`` (``[]``), the time
    ``bound`` (exact), the formula as a nested tuple, and the source text."""

    kind: str
    bound: Fraction
    formula: Any
    text: str


def _tokens(text: str) -> list[tuple[str, str, int]]:
    out = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise QueryError(f"query column {pos + 1}: unexpected character "
                             f"{text[pos:].lstrip()[:1]!r}")
        kind = m.lastgroup or "op"
        start = m.start(kind)
        out.append((kind, m.group(kind), start))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.toks = _tokens(text)
        self.i = 0

    def peek(self) -> tuple[str, str, int] | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def where(self) -> str:
        t = self.peek()
        return f"column {t[2] + 1}" if t else f"column {len(self.text) + 1}"

    def found(self) -> str:
        t = self.peek()
        return "end of query" if t is None else repr(t[1])

    def expect(self, val: str) -> None:
        t = self.peek()
        if t is None or t[1] != val:
            raise QueryError(f"query {self.where()}: expected {val!r}, found {self.found()}")
        self.i += 1

    def accept(self, *vals: str) -> str | None:
        t = self.peek()
        if t is not None and t[1] in vals:
            self.i += 1
            return t[1]
        return None

    def number(self) -> Fraction:
        neg = self.accept("-") is not None
        t = self.peek()
        if t is None or t[0] != "num":
            raise QueryError(f"query {self.where()}: expected a number, found {self.found()}")
        self.i += 1
        v = parse_frac(t[1]) if "e" not in t[1].lower() else Fraction(float(t[1]))
        return -v if neg else v

    def query(self) -> Query:
        t = self.peek()
        if t is None or t[1] != "Pr":
            raise QueryError(f"query {self.where()}: a query starts with 'Pr[<= T]'")
        self.i += 1
        self.expect("[")
        self.expect("<=")
        bound = self.number()
        if bound < 0:
            raise QueryError("query: the time bound must be >= 0")
        self.expect("]")
        self.expect("(")
        op = self.accept("<>", "[]")
        if op is None:
            raise QueryError(f"query {self.where()}: expected '<>' or '[]', found "
                             f"{self.found()}")
        f = self.imply()
        self.expect(")")
        if self.peek() is not None:
            raise QueryError(f"query {self.where()}: unexpected {self.found()} after the query")
        return Query("diamond" if op == "<>" else "box", bound, f, self.text)

    def imply(self) -> Any:
        left = self.disj()
        if self.accept("imply"):
            return ("or", ("not", left), self.imply())
        return left

    def disj(self) -> Any:
        left = self.conj()
        while self.accept("||", "or"):
            left = ("or", left, self.conj())
        return left

    def conj(self) -> Any:
        left = self.neg()
        while self.accept("&&", "and"):
            left = ("and", left, self.neg())
        return left

    def neg(self) -> Any:
        if self.accept("!", "not"):
            return ("not", self.neg())
        return self.atom()

    def atom(self) -> Any:
        if self.accept("("):
            f = self.imply()
            self.expect(")")
            return f
        t = self.peek()
        if t is None or t[0] != "name":
            raise QueryError(f"query {self.where()}: expected a proposition, found "
                             f"{self.found()}")
        self.i += 1
        name = t[1]
        if name in ("true", "false"):
            return ("const", name == "true")
        op = self.accept("<", "<=", "==", "!=", ">=", ">")
        if op is None:
            if "." not in name:
                raise QueryError(f"query column {t[2] + 1}: {name!r} needs a comparison "
                                 "(e.g. pointing_deg > 0.18) or is not Process.Location")
            return ("loc", name)
        val = self.number()
        if name in SIGNAL_NAMES:
            return ("cmp", "signal", name, op, float(val))
        if "." in name:
            return ("cmp", "var", name, op, _int(val, name))
        return ("cmp", "event", name, op, _int(val, name))


def _int(v: Fraction, name: str) -> int:
    if v.denominator != 1:
        raise QueryError(f"query: {name} is compared with the non-integer {v}")
    return int(v)


def parse_query(text: str, net: Network | None = None) -> Query:
    """Parse ``text``; with ``net``, check that every name refers to the model.

    Raises
    ------
    QueryError
        Naming the column, or the unknown process / location / variable / event.
    """
    q = _Parser(text).query()
    if net is not None:
        _check_names(q.formula, net)
    return q


def _check_names(f: Any, net: Network) -> None:
    tag = f[0]
    if tag in ("and", "or"):
        _check_names(f[1], net)
        _check_names(f[2], net)
    elif tag == "not":
        _check_names(f[1], net)
    elif tag == "loc":
        proc, _, loc = f[1].partition(".")
        ps = {p.name: p for p in net.processes}
        if proc not in ps:
            raise QueryError(f"query: no process {proc!r} in model {net.name}")
        tmpl = net.template(ps[proc].template)
        names = [lc.name for lc in tmpl.locations]
        if loc not in names:
            raise QueryError(f"query: process {proc} has no location {loc!r} (locations: "
                             f"{', '.join(names)})")
    elif tag == "cmp" and f[1] == "event":
        try:
            ch = net.channel(f[2])
        except KeyError:
            raise QueryError(f"query: {f[2]!r} is neither a signal ({', '.join(SIGNAL_NAMES)})"
                             f" nor an event of model {net.name}") from None
        if not ch.input:
            raise QueryError(f"query: channel {f[2]!r} is not an input event")
    elif tag == "cmp" and f[1] == "var":
        proc, _, var = f[2].partition(".")
        ps = {p.name: p for p in net.processes}
        if proc not in ps:
            raise QueryError(f"query: no process {proc!r} in model {net.name}")
        tmpl = net.template(ps[proc].template)
        vnames = [v.name for v in tmpl.ints] + [v.name for v in net.ints]
        if var not in vnames:
            raise QueryError(f"query: process {proc} has no variable {var!r}")


_OPS = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, "==": lambda a, b: a == b,
        "!=": lambda a, b: a != b, ">=": lambda a, b: a >= b, ">": lambda a, b: a > b}


def _eval(f: Any, obs: dict[str, Any]) -> bool:
    tag = f[0]
    if tag == "const":
        return bool(f[1])
    if tag == "and":
        return _eval(f[1], obs) and _eval(f[2], obs)
    if tag == "or":
        return _eval(f[1], obs) or _eval(f[2], obs)
    if tag == "not":
        return not _eval(f[1], obs)
    if tag == "loc":
        proc, _, loc = f[1].partition(".")
        return bool(obs["locations"].get(proc) == loc)
    _, kind, name, op, val = f
    if kind == "signal":
        v = obs["signals"].get(name)
        if v is None:
            return False
        return bool(_OPS[op](v, val))
    if kind == "var":
        v = obs["vars"].get(name)
        if v is None:
            raise QueryError(f"query: no variable {name!r} in the run")
        return bool(_OPS[op](v, val))
    return bool(_OPS[op](obs["counts"].get(name, 0), val))


def observations(run: Any, samples: bool = True) -> list[dict[str, Any]]:
    """The observations of a run (see the module docstring): phases, then (``samples``) the
    recorded samples, then the final state."""
    recs = [r for r in run.trace if r.get("src") == "supervisor"]
    state_at: list[tuple[Fraction, dict[str, str], dict[str, int]]] = [
        (parse_frac(r["time"]), r["locations"], r["vars"]) for r in recs]
    out: list[dict[str, Any]] = []
    counts: dict[str, int] = {}
    energy = 0.0
    ev = sorted(run.events, key=lambda e: parse_frac(e["time"]))
    ei = 0
    si = 0
    for p in run.phases:
        t0 = parse_frac(p["t_enter"])
        t1 = parse_frac(p["t_exit"])
        while ei < len(ev) and parse_frac(ev[ei]["time"]) < t0 or (
                ei < len(ev) and parse_frac(ev[ei]["time"]) == t0 and t1 > t0):
            counts[ev[ei]["event"]] = counts.get(ev[ei]["event"], 0) + 1
            ei += 1
        # the supervisor state during the phase: the last record at its entry
        while si + 1 < len(state_at) and state_at[si + 1][0] <= t0:
            si += 1
        locs, vars_ = state_at[si][1], state_at[si][2]
        energy += float(p["energy_J"])
        sig = {"pointing_deg": p["max_pointing_deg"], "range_error_m": p["max_range_error_m"],
               "formation_error_m": p.get("max_formation_error_m"), "energy_J": energy}
        out.append({"t": t0, "t_exit": t1, "locations": locs, "vars": vars_,
                    "signals": sig, "counts": dict(counts)})
    if samples and out:
        # recorded samples, with the phase they fall in (float times suffice: ordering only)
        import bisect

        t = run.samples["t"]
        pv = run.samples["pointing_deg"]
        fv = run.samples.get("formation_error_m", np.full(len(t), np.nan))
        starts = [float(o["t"]) for o in out]
        phase_obs = list(out)
        for k in range(len(t)):
            j = max(bisect.bisect_left(starts, float(t[k])) - 1, 0)
            o = phase_obs[j]
            out.append({"t": Fraction(float(t[k])), "locations": o["locations"],
                        "vars": o["vars"], "counts": o["counts"],
                        "signals": {"pointing_deg": float(pv[k]),
                                    "formation_error_m": None if np.isnan(fv[k])
                                    else float(fv[k])}})
    # the final state (after the last event/edge)
    if recs:
        last = recs[-1]
        out.append({"t": parse_frac(last["time"]), "locations": last["locations"],
                    "vars": last["vars"], "signals": {}, "counts": _all_counts(run),
                    "state_only": True})
    return out


def _all_counts(run: Any) -> dict[str, int]:
    c: dict[str, int] = {}
    for e in run.events:
        c[e["event"]] = c.get(e["event"], 0) + 1
    return c


def _has_signal(f: Any) -> bool:
    if f[0] in ("and", "or"):
        return _has_signal(f[1]) or _has_signal(f[2])
    if f[0] == "not":
        return _has_signal(f[1])
    return bool(f[0] == "cmp" and f[1] == "signal")


def evaluate(q: Query, run: Any) -> bool:
    """Whether the run satisfies the path formula of ``q`` within its bound.

    A run that failed (incomplete) before reaching the bound satisfies ``<> φ`` only if
    ``φ`` was seen before the failure, and never satisfies ``[] ψ`` (it cannot be shown).
    """
    sig = _has_signal(q.formula)
    obs = []
    for o in observations(run, samples=sig):
        if o["t"] > q.bound:
            continue
        if sig and o.get("state_only"):
            continue  # the final state carries no plant signal (its phase's does)
        if sig and o.get("t_exit") is not None and o["t_exit"] > q.bound:
            # a phase that runs past the bound: its maximum may lie after it, so only its
            # recorded samples up to the bound speak for its signals
            continue
        obs.append(o)
    if q.kind == "diamond":
        return any(_eval(q.formula, o) for o in obs)
    if not run.complete:
        return False
    return all(_eval(q.formula, o) for o in obs)
