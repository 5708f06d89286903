"""Export a network to TChecker's text format (``.tck``), so an open checker can re-verify it.

TChecker has no templates, no parameters and no constants: every process is written out with
its template's locations and edges, template arguments, constants and parameters (at the chosen
valuation, default: the declared defaults) are inlined as numbers, and process-local clocks and
integers are named ``Process.name`` (TChecker identifiers may contain dots).  A constant array
read with a variable index (VTXO's ``DUR[obj]``) becomes a nested ``(if i==0 then .. else ..)``
term, provided the index provably stays inside the array.

Synchronisation, the TChecker way (sync vectors over per-process events):

* internal edges carry the asynchronous event ``tau``;
* an input-channel receiver carries ``in.c``, which appears in no sync vector: it fires alone;
* binary channel ``c``: sender edges carry ``snd.c``, receiver edges ``rcv.c``, and one sync
  vector ``S@snd.c:R@rcv.c`` is written for every sender process ``S`` and receiver process
  ``R`` (``S != R``); an element of a channel array ``c[k]`` is the event ``snd.c.k``; a channel
  index that depends on a variable is split into one edge per value with the guard ``i == k``;
* broadcast channel ``c``: one vector per sender, ``S@snd.c`` with every potential receiver
  *weakly* (``R@rcv.c?``).  TChecker decides a weak participant's joining on locations alone,
  while UPPAAL (and tafsm) let the receiver's guard decide; so a broadcast receiver whose guard
  is not statically true is refused;
* edges on a binary channel that no process can complete are left out (they can never fire),
  with a comment saying so.

Refused with :class:`~tafsm.export.ExportError` (rather than dropped): urgent channels (TChecker
has no urgent events), imported C-like functions (TChecker has statements but no functions, and
tafsm does not inline them), arrays whose cells start with different values, data-dependent
broadcast receivers, data guards whose disjunctive normal form has more than 64 terms.

Differences that do not matter for models that verify cleanly: TChecker deems an out-of-range
assignment "not executable" where tafsm and UPPAAL report an error; edge priorities (which do
not change verification) and the query catalogue are written as comments.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping

from .. import __version__
from ..expr import (
    NEGATE,
    And,
    BinOp,
    BoolConst,
    BoolExpr,
    ClockConstraint,
    Cmp,
    Index,
    IntExpr,
    Neg,
    Not,
    Or,
    Ref,
)
from ..functions import CBool, CInt
from ..ir import Assign, Edge, Effect, IntDecl, Network, Reset, Template
from ..expressions.bindings import (
    ArgBinding,
    ClockBinding,
    ConstBinding,
    ParamBinding,
    VarBinding,
    resolve,
)
from ..expressions.carith import c_compare
from ..expressions.intervals import TOP, Interval, constant, interval, select
from . import ExportError

__all__ = ["to_tchecker", "MAX_DNF"]

#: Largest number of disjuncts a data guard may expand into (one TChecker edge each).
MAX_DNF = 64
#: Largest number of values a variable channel index may take (one edge each).
MAX_SPLIT = 64

_KEYWORDS = {"clock", "edge", "event", "int", "location", "process", "sync", "system", "if",
             "then", "else", "end", "while", "do", "local", "nop"}


class _Proc:
    """One process, flattened: its template, argument values and name maps."""

    def __init__(self, exp: _Exporter, name: str, t: Template, args: tuple[int, ...]):
        self.exp = exp
        self.name = name
        self.t = t
        self.args = {a.name: v for a, v in zip(t.args, args)}

    # ---- names and values (the shared resolver: tafsm.expressions.bindings) ----------------
    def value(self, name: str) -> int | tuple[int, ...] | None:
        """The value of a constant, argument or (fixed) parameter; None for anything else."""
        b = resolve(self.exp.net, self.t, name)
        if isinstance(b, ArgBinding):
            return self.args[name]
        if isinstance(b, ConstBinding):
            return b.value
        if isinstance(b, ParamBinding):
            return self.exp.values.get(name)
        return None

    def var(self, name: str) -> tuple[str, IntDecl]:
        b = resolve(self.exp.net, self.t, name)
        if not isinstance(b, VarBinding):
            raise ExportError(f"'{name}' is not a variable", self.where())
        return (f"{self.name}.{name}" if b.local else name), b.decl

    def clock(self, name: str) -> str:
        b = resolve(self.exp.net, self.t, name)
        return f"{self.name}.{name}" if isinstance(b, ClockBinding) and b.local else name

    def where(self, e: Edge | None = None) -> str:
        w = f"process {self.name} (template {self.t.name})"
        return w if e is None else f"{w}, edge {e.label()}"

    # ---- integer terms ------------------------------------------------------------------
    def _bounds(self, name: str, idx: Interval | None, ranges: bool) -> Interval:
        """Bounds of a name for the shared interval analysis: constants and arguments are
        points; variables are their declared range (``ranges``) or unknown (folding)."""
        v = self.value(name)
        if isinstance(v, int):
            return v, v
        if isinstance(v, tuple):
            if idx is not None and idx[0] is not None and idx[0] == idx[1] \
                    and not 0 <= idx[0] < len(v):
                raise ExportError(f"index {idx[0]} out of bounds for {name}[{len(v)}]",
                                  self.where())
            return select([(x, x) for x in v], idx or TOP)
        if not ranges:
            return TOP
        _, d = self.var(name)
        return d.lo, d.hi

    def _zero(self, e: BinOp) -> None:
        raise ExportError(f"division by zero in '{e}'", self.where())

    def const(self, e: IntExpr) -> int | None:
        """The value of ``e`` if it does not depend on variables."""
        return constant(e, lambda n, i: self._bounds(n, i, False), self._zero)

    def interval(self, e: IntExpr) -> tuple[int, int] | None:
        lo, hi = interval(e, lambda n, i: self._bounds(n, i, True), self._zero)
        return None if lo is None or hi is None else (lo, hi)

    def term(self, e: IntExpr, where: str) -> str:
        if isinstance(e, (CInt, CBool)):
            raise ExportError(f"'{e}' calls an imported C-like function or uses an operator "
                              "TChecker lacks (TChecker has no functions; tafsm does not inline "
                              "them)", where)
        v = self.const(e)
        if v is not None:
            return str(v) if v >= 0 else f"({v})"
        if isinstance(e, Ref):
            return self.var(e.name)[0]
        if isinstance(e, Index):
            arr = self.value(e.base.name)
            idx = self.term(e.index, where)
            if isinstance(arr, tuple):
                rng = self.interval(e.index)
                if rng is None or rng[0] < 0 or rng[1] >= len(arr):
                    raise ExportError(
                        f"constant array {e.base.name}[{len(arr)}] read at index '{e.index}', "
                        "which is not provably in bounds (TChecker has no constant arrays; the "
                        "lookup is written as if-then-else only when it cannot go out of "
                        "bounds)", where)
                out = str(arr[rng[1]])
                for k in range(rng[1] - 1, rng[0] - 1, -1):
                    out = f"(if {idx}=={k} then {arr[k]} else {out})"
                return out
            return f"{self.var(e.base.name)[0]}[{idx}]"
        if isinstance(e, Neg):
            return f"(-{self.term(e.arg, where)})"
        if isinstance(e, BinOp):
            return f"({self.term(e.left, where)}{e.op}{self.term(e.right, where)})"
        raise ExportError(f"cannot write '{e}' for TChecker", where)

    # ---- conditions ---------------------------------------------------------------------
    def dnf(self, g: BoolExpr, where: str, neg: bool = False) -> list[list[Cmp]]:
        """Disjunctive normal form over integer comparisons (constants folded)."""
        if isinstance(g, (CInt, CBool)):
            raise ExportError(f"'{g}' calls an imported C-like function (TChecker has no "
                              "functions; tafsm does not inline them)", where)
        if isinstance(g, BoolConst):
            return [[]] if g.value != neg else []
        if isinstance(g, Not):
            return self.dnf(g.arg, where, not neg)
        if isinstance(g, Cmp):
            op = NEGATE[g.op] if neg else g.op
            a, b = self.const(g.left), self.const(g.right)
            if a is not None and b is not None:
                return [[]] if c_compare(op, a, b) else []
            return [[Cmp(op, g.left, g.right)]]
        if isinstance(g, (And, Or)):
            conj = isinstance(g, And) != neg
            parts = [self.dnf(a, where, neg) for a in g.args]
            if conj:
                out: list[list[Cmp]] = [[]]
                for p in parts:
                    out = [x + y for x in out for y in p]
                    if len(out) > MAX_DNF:
                        raise ExportError(f"the data guard '{g}' expands into more than {MAX_DNF} "
                                          "TChecker edges (TChecker guards are conjunctions)",
                                          where)
                return out
            out = [x for p in parts for x in p]
            if [] in out:  # one disjunct is true: the whole condition is
                return [[]]
            if len(out) > MAX_DNF:
                raise ExportError(f"the data guard '{g}' expands into more than {MAX_DNF} "
                                  "TChecker edges (TChecker guards are conjunctions)", where)
            return out
        if isinstance(g, ClockConstraint):
            raise ExportError(f"clock constraint '{g}' inside a data condition", where)
        raise ExportError(f"cannot write condition '{g}' for TChecker", where)

    def cmp_text(self, c: Cmp, where: str) -> str:
        return f"{self.term(c.left, where)}{c.op}{self.term(c.right, where)}"

    def clock_text(self, c: ClockConstraint, where: str) -> str:
        lhs = self.clock(c.x.name) if c.y is None else f"{self.clock(c.x.name)}-{self.clock(c.y.name)}"
        return f"{lhs}{c.op}{self.term(c.bound, where)}"


class _Exporter:
    def __init__(self, net: Network, values: Mapping[str, int]):
        self.net = net
        self.values = dict(values)

    def int_decl(self, name: str, d: IntDecl, where: str) -> str:
        cells = d.initial_cells()
        if len(set(cells)) > 1:
            raise ExportError(f"array '{d.name}' starts with different values in its cells "
                              f"{list(cells)} (a TChecker array has one initial value)", where)
        return f"int:{d.size or 1}:{d.lo}:{d.hi}:{cells[0]}:{name}"

    def run(self) -> str:
        net = self.net
        if net.functions or any(t.functions for t in net.templates):
            fns = [f.name for f in net.functions] + [f.name for t in net.templates for f in t.functions]
            raise ExportError(f"imported C-like functions ({', '.join(fns)}): TChecker 0.8 has "
                              "statements (if/while/local) but no functions or calls, and tafsm "
                              "does not inline them", f"network {net.name}")
        for c in net.channels:
            if c.urgent:
                raise ExportError("urgent channel: TChecker has no urgent events",
                                  f"channel {c.name}")
        sysname = re.sub(r"[^A-Za-z0-9_]", "_", net.name)
        head = [f"# Generated by tafsm {__version__} from model '{net.name}' "
                f"(sha256 {net.sha256()}); regenerate it rather than editing it.",
                f"# Time unit: {net.time_unit}.  Processes are templates expanded; constants, "
                "template arguments and parameters are inlined."]
        for p in net.params:
            unit = f" {p.unit}" if p.unit else ""
            head.append(f"# parameter {p.name} = {self.values[p.name]} (range [{p.lo}, {p.hi}]{unit}"
                        "; the tafsm checkers cover the whole range)")
        for q in net.queries:
            exp = q.expected or "unknown"
            head.append(f"# query {q.id}: {q.formula}   (expected: {exp})")
        head += ["", f"system:{sysname}", ""]
        decls: list[str] = []
        for c in net.clocks:
            decls.append(f"clock:1:{c.name}")
        for d in net.ints:
            decls.append(self.int_decl(d.name, d, f"network {net.name}"))
        procs = [_Proc(self, p.name, net.template(p.template), p.args) for p in net.processes]
        # pass 1: every process's edges with their events
        bodies: list[list[str]] = []
        events: dict[str, None] = {"tau": None}
        senders: dict[str, list[str]] = {}  # event key "c" / "c.k" -> processes sending
        receivers: dict[str, list[str]] = {}
        pending: list[tuple[_Proc, list[tuple[str, str, str, str | None, str, list[str]]]]] = []
        for pr in procs:
            rows: list[tuple[str, str, str, str | None, str, list[str]]] = []
            for e in pr.t.edges:
                rows.extend(self.edge_rows(pr, e))
            for (_src, _tgt, kind, key, _attrs, _notes) in rows:
                if kind == "snd":
                    senders.setdefault(key, [])  # type: ignore[arg-type]
                    if pr.name not in senders[key]:  # type: ignore[index]
                        senders[key].append(pr.name)  # type: ignore[index]
                elif kind == "rcv":
                    receivers.setdefault(key, [])  # type: ignore[arg-type]
                    if pr.name not in receivers[key]:  # type: ignore[index]
                        receivers[key].append(pr.name)  # type: ignore[index]
            pending.append((pr, rows))
        syncs: list[str] = []
        bcast = {c.name for c in net.channels if c.broadcast}
        live: set[tuple[str, str, str]] = set()  # (process, kind, key) with a partner
        for key in sorted(set(senders) | set(receivers), key=_natural):
            ch = key.split(".")[0]
            ss, rs = senders.get(key, []), receivers.get(key, [])
            if ch in bcast:
                for s in ss:
                    live.add((s, "snd", key))
                    others = [r for r in rs if r != s]
                    for r in others:
                        live.add((r, "rcv", key))
                    if others:
                        syncs.append(f"sync:{s}@snd.{key}" + "".join(f":{r}@rcv.{key}?" for r in others))
            else:
                for s in ss:
                    for r in rs:
                        if r != s:
                            syncs.append(f"sync:{s}@snd.{key}:{r}@rcv.{key}")
                            live.add((s, "snd", key))
                            live.add((r, "rcv", key))
        for pr, rows in pending:
            body = [f"# process {pr.name} = {pr.t.name}({', '.join(map(str, pr.args.values()))})",
                    f"process:{pr.name}"]
            for c in pr.t.clocks:
                body.append(f"clock:1:{pr.name}.{c.name}")
            for d in pr.t.ints:
                body.append(self.int_decl(f"{pr.name}.{d.name}", d, pr.where()))
            for loc in pr.t.locations:
                attrs = []
                if loc.name == pr.t.initial:
                    attrs.append("initial:")
                if loc.urgent:
                    attrs.append("urgent:")
                if loc.committed:
                    attrs.append("committed:")
                if loc.invariant:
                    w = f"{pr.where()}, location {loc.name}"
                    attrs.append("invariant:" + "&&".join(pr.clock_text(c, w) for c in loc.invariant))
                labels = [f"{pr.name}.{loc.name}"] + (["safe"] if loc.safe else [])
                attrs.append("labels:" + ",".join(labels))
                body.append(f"location:{pr.name}:{loc.name}{{{' : '.join(attrs)}}}")
            for src, tgt, kind, key, attrs, notes in rows:
                body.extend(f"# {n}" for n in notes)
                if kind == "none":
                    continue
                if kind in ("snd", "rcv") and (pr.name, kind, key) not in live:
                    body.append(f"# left out (no process can complete {kind}.{key}, so it never "
                                f"fires): {src} -> {tgt}")
                    continue
                ev = {"tau": "tau", "in": f"in.{key}", "snd": f"snd.{key}", "rcv": f"rcv.{key}"}[kind]
                events[ev] = None
                body.append(f"edge:{pr.name}:{src}:{tgt}:{ev}{{{attrs}}}")
            body.append("")
            bodies.append(body)
        out = head + [f"event:{e}" for e in events] + [""] + decls + ([""] if decls else [])
        for b in bodies:
            out.extend(b)
        out.extend(syncs)
        self.check_names(events)
        return "\n".join(out).rstrip("\n") + "\n"

    def check_names(self, events: Iterable[str]) -> None:
        net = self.net
        names = [d.name for d in (*net.clocks, *net.ints)] + [p.name for p in net.processes]
        for n in names:
            if n in _KEYWORDS:
                raise ExportError(f"name '{n}' is a TChecker keyword", f"network {net.name}")
        clash = set(names) & set(events)
        if clash:
            raise ExportError(f"name(s) {', '.join(sorted(clash))} clash with TChecker events",
                              f"network {net.name}")

    def edge_rows(self, pr: _Proc, e: Edge) -> list[tuple[str, str, str, str | None, str, list[str]]]:
        where = pr.where(e)
        notes: list[str] = []
        if e.priority is not None:
            notes.append(f"edge {e.name or ''} priority {e.priority} (not expressible in TChecker; "
                         "priorities do not change verification)".replace("edge  ", "edge "))
        clock = [pr.clock_text(c, where) for c in e.clock_guard]
        disjuncts = pr.dnf(e.data_guard, where)
        if not disjuncts:
            return [(e.source, e.target, "none", None, "", notes + [
                f"left out (its guard is false for these arguments): {e.label()}"])]
        ups = []
        for u in e.updates:
            if isinstance(u, Reset):
                ups.append(f"{pr.clock(u.clock)}={pr.term(u.value, where)}")
            elif isinstance(u, Assign):
                tgt = u.target
                if isinstance(tgt, Index):
                    ups.append(f"{pr.var(tgt.base.name)[0]}[{pr.term(tgt.index, where)}]="
                               f"{pr.term(u.value, where)}")
                else:
                    ups.append(f"{pr.var(tgt.name)[0]}={pr.term(u.value, where)}")
            elif isinstance(u, Effect):
                raise ExportError(f"update '{u}' calls an imported C-like function (TChecker has "
                                  "no functions; tafsm does not inline them)", where)
        do = ";".join(ups)
        # which event(s)
        variants: list[tuple[str, str | None, list[str]]] = []  # (kind, key, extra literals)
        if e.sync is None:
            variants.append(("tau", None, []))
        else:
            ch = self.net.channel(e.sync.channel)
            kind = "in" if ch.input else ("snd" if e.sync.direction == "!" else "rcv")
            if e.sync.index is None:
                variants.append((kind, ch.name, []))
            else:
                k = pr.const(e.sync.index)
                if k is not None:
                    if not 0 <= k < (ch.size or 0):
                        raise ExportError(f"channel index {k} out of bounds for "
                                          f"{ch.name}[{ch.size}]", where)
                    variants.append((kind, f"{ch.name}.{k}", []))
                else:
                    if ch.broadcast and kind == "rcv":
                        raise ExportError(
                            f"broadcast receiver on {ch.name}[{e.sync.index}]: the index depends "
                            "on data, so whether the process joins depends on data, which "
                            "TChecker's weak synchronisation cannot express", where)
                    rng = pr.interval(e.sync.index)
                    if rng is None or rng[1] - rng[0] + 1 > MAX_SPLIT:
                        raise ExportError(f"channel index '{e.sync.index}' cannot be split over "
                                          "a small range of values", where)
                    idx = pr.term(e.sync.index, where)
                    for k in range(max(rng[0], 0), min(rng[1], (ch.size or 0) - 1) + 1):
                        variants.append((kind, f"{ch.name}.{k}", [f"{idx}=={k}"]))
            if ch.broadcast and kind == "rcv" and disjuncts != [[]]:
                raise ExportError(
                    f"broadcast receiver on {ch.name} with the data guard '{e.data_guard}': "
                    "TChecker lets a weak participant join on its location alone, while UPPAAL "
                    "and tafsm let the receiver's guard decide", where)
        rows = []
        for kind, key, extra in variants:
            for conj in disjuncts:
                lits = clock + [pr.cmp_text(c, where) for c in conj] + extra
                attrs = []
                if lits:
                    attrs.append("provided:" + "&&".join(lits))
                if do:
                    attrs.append("do:" + do)
                rows.append((e.source, e.target, kind, key, " : ".join(attrs), list(notes)))
                notes = []
        return rows


def _natural(s: str) -> list[object]:
    return [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", s)]


def to_tchecker(network: Network, params: Mapping[str, int] | None = None) -> str:
    """The network in TChecker's text format (see the module docstring).

    Raises :class:`~tafsm.export.ExportError` for what TChecker cannot express faithfully.

    >>> from tafsm.missions import get_model
    >>> tck = to_tchecker(get_model("vtxo"))
    >>> "system:vtxo" in tck and "edge:Mission:Science:Stabilization:in.accuracy_lost" in tck
    True
    """
    values = network.default_params()
    for k, v in (params or {}).items():
        p = network.param(k)
        if not p.lo <= v <= p.hi:
            raise ExportError(f"value {v} outside [{p.lo}, {p.hi}]", f"parameter {k}")
        values[k] = v
    return _Exporter(network, values).run()
