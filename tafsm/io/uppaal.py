"""Import UPPAAL XML (the 4.x/5 flat ``nta`` format) into the tafsm IR.

:func:`load_uppaal` / :func:`loads_uppaal` read global and template declarations (clocks,
bounded integers and arrays, ``bool`` as ``int[0,1]``, constants, channels incl. ``broadcast``,
``urgent`` and channel arrays, simple ``typedef int[a,b] T``), C-like functions (see
:mod:`tafsm.functions`), template parameters, locations (invariants, urgent, committed),
transitions (select, guard, synchronisation, assignment), the system definition
(``P = T(1);`` and ``system T;`` with automatic instantiation), and the queries section.

What is done at import time (documented in ``docs/interop.md``):

* ``select i : T`` is expanded into one edge per value (``i`` replaced by the value);
  ``forall``/``exists``/``sum`` in labels are expanded into ``&&``/``||``/``+``;
* ``system T;`` instantiates ``T`` once per valuation of its parameters; processes are named
  like :meth:`tafsm.dsl.NetworkBuilder.system` does (``T0``, ``T1`` ... or ``T_1_2``); a
  template without parameters named in the system line becomes process ``T`` of template
  ``T_tmpl``.  Query formulas are rewritten to match: ``T(1).loc`` becomes ``T1.loc``,
  a quantifier over process indices is expanded, and typedef names in quantifiers become
  ``int[lo,hi]``;
* what tafsm wrote (parameters, input channels, edge names and priorities, safe locations,
  query ids/outcomes/kinds) is restored from ``@tafsm {...}`` markers in comments.

Everything outside the supported subset is refused with a :class:`tafsm.errors.ModelError`
that names the construct, the template and the line.  Parsing is XXE-safe: any DOCTYPE with an
internal subset, any ENTITY declaration and any external entity is refused, and nothing is
fetched.

>>> net = loads_uppaal('''<nta><declaration>clock x;</declaration>
... <template><name>P</name><location id="a"><name>A</name>
... <label kind="invariant">x &lt;= 2</label></location><init ref="a"/>
... <transition><source ref="a"/><target ref="a"/>
... <label kind="guard">x &gt;= 1</label><label kind="assignment">x = 0</label></transition>
... </template><system>system P;</system></nta>''')
>>> [p.name for p in net.processes], net.templates[0].name
(['P'], 'P_tmpl')
>>> print(net.templates[0].edges[0].label())
A -> A {x >= 1; x = 0}
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from itertools import product
from typing import Any
from xml.parsers import expat

from ..dsl import split_guard
from ..errors import ModelError, SemanticsError, SourceRef, ValidationError
from ..expr import (
    FALSE,
    TRUE,
    And,
    BinOp,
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
from ..expressions.carith import c_arith, c_compare
from ..lexer import tokenize
from ..expressions.intervals import iv_arith, iv_neg
from ..functions import (
    INT_MAX,
    INT_MIN,
    CBool,
    CInt,
    CStmt,
    FAssign,
    FBin,
    FCall,
    FCond,
    FExpr,
    FIncDec,
    FIndex,
    FLocal,
    FModel,
    FNum,
    FParam,
    FType,
    FUn,
    FunctionDef,
    SBlock,
    SDo,
    SExpr,
    SFor,
    SIf,
    SLocal,
    SRange,
    SReturn,
    SWhile,
    writes_model,
)
from ..ir import (
    Assign,
    ChannelDecl,
    ClockDecl,
    ConstDecl,
    Edge,
    Effect,
    IntDecl,
    Location,
    Network,
    ParamDecl,
    Process,
    Query,
    Reset,
    Sync,
    Template,
    TemplateArg,
)
from . import cparse as C

__all__ = ["load_uppaal", "loads_uppaal", "parse_xml", "XNode", "MARKER"]

#: Marker that introduces tafsm's machine-readable metadata inside UPPAAL comments.
MARKER = "@tafsm"
_MARKER_RE = re.compile(r"@tafsm\s+(\{.*\})")

#: Largest number of edges one transition's ``select`` may expand into.
MAX_SELECT = 4096


# --------------------------------------------------------------------------------------------
# safe XML


@dataclass
class XNode:
    """An XML element: tag, attributes, children, text and the line it (and its text) starts."""

    tag: str
    attrs: dict[str, str]
    line: int
    children: list[XNode] = field(default_factory=list)
    parts: list[str] = field(default_factory=list, repr=False)
    text_line: int | None = None

    @property
    def text(self) -> str:
        return "".join(self.parts)

    def find(self, tag: str) -> XNode | None:
        for c in self.children:
            if c.tag == tag:
                return c
        return None

    def findall(self, tag: str) -> list[XNode]:
        return [c for c in self.children if c.tag == tag]


class _Refused(Exception):
    def __init__(self, msg: str, line: int):
        self.msg = msg
        self.line = line


def parse_xml(data: str | bytes, filename: str = "<string>") -> XNode:
    """Parse XML safely: no DTD internal subset, no entity declarations, no external entities
    (nothing is ever fetched).  Malformed XML raises :class:`ModelError` with the line.

    >>> parse_xml("<a><b x='1'>hi</b></a>").children[0].text
    'hi'
    """
    if isinstance(data, str):
        parser = expat.ParserCreate(encoding="utf-8")
        raw = data.encode("utf-8")
    else:
        parser = expat.ParserCreate()
        raw = data
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[XNode] = []
    root: list[XNode] = []

    def line() -> int:
        return parser.CurrentLineNumber

    def start(tag: str, attrs: dict[str, str]) -> None:
        n = XNode(tag, dict(attrs), line())
        if stack:
            stack[-1].children.append(n)
        else:
            root.append(n)
        stack.append(n)

    def end(tag: str) -> None:
        stack.pop()

    def chars(s: str) -> None:
        if stack:
            n = stack[-1]
            if n.text_line is None:
                n.text_line = line()
            n.parts.append(s)

    def doctype(name: str, sysid: str | None, pubid: str | None, has_internal: int) -> None:
        if has_internal:
            raise _Refused("a DOCTYPE with an internal subset (entity or DTD declarations) is "
                           "refused (XXE protection)", line())

    def entity(*args: Any) -> None:
        raise _Refused("an ENTITY declaration is refused (XXE protection)", line())

    def external(*args: Any) -> int:
        raise _Refused("an external entity reference is refused (XXE protection)", line())

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = entity
    parser.UnparsedEntityDeclHandler = entity
    parser.NotationDeclHandler = entity
    parser.ExternalEntityRefHandler = external
    try:
        parser.Parse(raw, True)
    except _Refused as exc:
        raise ModelError(exc.msg, "XML", SourceRef(filename, exc.line)) from None
    except expat.ExpatError as exc:
        msg = expat.errors.messages.get(exc.code, str(exc)) if hasattr(exc, "code") else str(exc)
        raise ModelError(f"malformed XML: {msg} (column {exc.offset + 1})", "XML",
                         SourceRef(filename, exc.lineno)) from None
    if not root:
        raise ModelError("empty XML document", "XML", SourceRef(filename, 1))
    return root[0]


# --------------------------------------------------------------------------------------------
# scopes and symbols


@dataclass
class Sym:
    """What a name means: ``kind`` one of clock, int, const, param, arg, chan, typedef, func,
    macro (a template constant depending on parameters), bound (a select/quantifier value)."""

    kind: str
    decl: Any
    line: int | None = None
    info: Any = None  # int: (lo, hi, size, is_bool); const: value; macro: (IntExpr, FExpr)


@dataclass
class TypeInfo:
    kind: str  # int | bool | clock | chan | void
    lo: int = INT_MIN
    hi: int = INT_MAX
    prefixes: tuple[str, ...] = ()
    bounded: bool = False  # declared with an explicit range (or bool)

    @property
    def const(self) -> bool:
        return "const" in self.prefixes


class Scope:
    def __init__(self, parent: Scope | None, template: str | None):
        self.parent = parent
        self.template = template
        self.syms: dict[str, Sym] = {}

    def get(self, name: str) -> Sym | None:
        s: Scope | None = self
        while s is not None:
            if name in s.syms:
                return s.syms[name]
            s = s.parent
        return None

    def is_local(self, name: str) -> bool:
        return name in self.syms

    def add(self, name: str, sym: Sym, err: Any) -> None:
        if name in self.syms:
            err(f"'{name}' is declared twice (first at line {self.syms[name].line})", sym.line)
        self.syms[name] = sym

    def typedefs(self) -> set[str]:
        out: set[str] = set()
        s: Scope | None = self
        while s is not None:
            out |= {n for n, v in s.syms.items() if v.kind == "typedef"}
            s = s.parent
        return out


# --------------------------------------------------------------------------------------------
# the importer


class _Importer:
    def __init__(self, root: XNode, filename: str):
        self.root = root
        self.file = filename
        self.glob = Scope(None, None)
        self.markers: list[dict[str, Any]] = []
        self.clocks: list[ClockDecl] = []
        self.ints: list[IntDecl] = []
        self.consts: list[ConstDecl] = []
        self.params: list[ParamDecl] = []
        self.channels: list[ChannelDecl] = []
        self.functions: list[FunctionDef] = []
        self.where = "global declarations"

    # ---- errors -------------------------------------------------------------------------
    def origin(self, line: int | None) -> SourceRef:
        return SourceRef(self.file, line)

    def fail(self, msg: str, line: int | None = None, where: str | None = None) -> Any:
        raise ModelError(msg, where or self.where, self.origin(line))

    def syntax(self, exc: C.CSyntaxError, where: str | None = None) -> Any:
        raise ModelError(exc.message, where or self.where, self.origin(exc.line)) from None

    # ---- markers ------------------------------------------------------------------------
    def read_markers(self, comments: list[tuple[int, str]]) -> list[dict[str, Any]]:
        out = []
        for line, text in comments:
            for m in _MARKER_RE.finditer(text):
                try:
                    d = json.loads(m.group(1))
                except ValueError:
                    self.fail(f"unreadable {MARKER} marker {m.group(1)!r}", line)
                if isinstance(d, dict):
                    d["_line"] = line
                    out.append(d)
        return out

    # ---- constant evaluation ------------------------------------------------------------
    def const_eval(self, e: Any, scope: Scope, env: dict[str, int] | None = None) -> int:
        """Evaluate a parse tree that must be constant (array sizes, ranges, initialisers)."""
        env = env or {}
        line = getattr(e, "line", None)
        if isinstance(e, C.Num):
            return e.value
        if isinstance(e, C.BoolLit):
            return int(e.value)
        if isinstance(e, C.Name):
            if e.id in env:
                return env[e.id]
            s = scope.get(e.id)
            if s is None:
                self.fail(f"undeclared name '{e.id}'", line)
            if s.kind == "const" and isinstance(s.info, int):
                return s.info
            if s.kind == "bound":
                return s.info
            if s.kind == "param":
                return s.info
            if s.kind in ("arg", "macro"):
                raise _NotConst(e.id)
            self.fail(f"'{e.id}' ({s.kind}) is not a constant", line)
        if isinstance(e, C.IndexE) and isinstance(e.base, C.Name):
            s = scope.get(e.base.id)
            if s is not None and s.kind == "const" and isinstance(s.info, tuple):
                i = self.const_eval(e.index, scope, env)
                if not 0 <= i < len(s.info):
                    self.fail(f"index {i} out of bounds for {e.base.id}[{len(s.info)}]", line)
                return s.info[i]
            self.fail(f"'{C.print_expr(e)}' is not a constant", line)
        if isinstance(e, C.Unary):
            v = self.const_eval(e.arg, scope, env)
            return {"-": -v, "+": v, "!": int(not v), "~": ~v}[e.op]
        if isinstance(e, C.Binary):
            a = self.const_eval(e.left, scope, env)
            if e.op == "&&":
                return int(bool(a) and bool(self.const_eval(e.right, scope, env)))
            if e.op == "||":
                return int(bool(a) or bool(self.const_eval(e.right, scope, env)))
            b = self.const_eval(e.right, scope, env)
            if e.op == "imply":
                return int((not a) or bool(b))
            if e.op in ("<", "<=", "==", "!=", ">=", ">"):
                return int(c_compare(e.op, a, b))
            try:
                return c_arith(e.op, a, b)
            except (SemanticsError, ValueError) as exc:  # division by zero, negative shift
                self.fail(f"{exc} in constant '{C.print_expr(e)}'", line)
        if isinstance(e, C.Ternary):
            c = self.const_eval(e.cond, scope, env)
            return self.const_eval(e.then if c else e.other, scope, env)
        self.fail(f"'{self._text(e)}' is not a constant expression", line)
        raise AssertionError

    @staticmethod
    def _text(e: Any) -> str:
        try:
            return C.print_expr(e)
        except TypeError:
            return type(e).__name__

    # ---- types --------------------------------------------------------------------------
    def type_info(self, t: C.TypeSpec, scope: Scope) -> TypeInfo:
        if "meta" in t.prefixes:
            self.fail("meta variables are not supported by tafsm", t.line)
        if t.base in ("int", "bool", "clock", "chan", "void"):
            if t.base == "int":
                if t.range is not None:
                    try:
                        lo = self.const_eval(t.range[0], scope)
                        hi = self.const_eval(t.range[1], scope)
                    except _NotConst as nc:
                        self.fail(f"a range bound depends on template parameter '{nc.name}' "
                                  "(not supported: ranges must be constant)", t.line)
                    return TypeInfo("int", lo, hi, t.prefixes, True)
                return TypeInfo("int", INT_MIN, INT_MAX, t.prefixes, False)
            if t.base == "bool":
                return TypeInfo("bool", 0, 1, t.prefixes, True)
            return TypeInfo(t.base, 0, 0, t.prefixes, False)
        s = scope.get(t.base)
        if s is None or s.kind != "typedef":
            self.fail(f"unknown type '{t.base}'", t.line)
        base: TypeInfo = s.info
        return TypeInfo(base.kind, base.lo, base.hi, tuple(dict.fromkeys(t.prefixes + base.prefixes)),
                        base.bounded)

    def dim_size(self, d: Any, scope: Scope, line: int | None) -> int:
        if isinstance(d, C.TypeSpec):
            ti = self.type_info(d, scope)
            if ti.kind not in ("int", "bool") or not ti.bounded:
                self.fail(f"array dimension '{C.print_type(d)}' is not a bounded integer type", line)
            if ti.lo != 0:
                self.fail(f"array indexed by '{C.print_type(d)}', a range not starting at 0 "
                          "(not supported)", line)
            return ti.hi - ti.lo + 1
        try:
            n = self.const_eval(d, scope)
        except _NotConst as nc:
            self.fail(f"array size depends on template parameter '{nc.name}' (not supported)", line)
        if n <= 0:
            self.fail(f"array size {n} must be positive", line)
        return n

    # ---- declarations -------------------------------------------------------------------
    def declarations(self, text: str, line0: int, scope: Scope, sink: _Sink,
                     system: bool = False) -> list[Any]:
        comments: list[tuple[int, str]] = []
        try:
            if system:
                decls, _ = C.parse_system(text, line0, scope.typedefs(), comments)
            else:
                decls, _ = C.parse_declarations(text, line0, scope.typedefs(), comments)
        except C.CSyntaxError as exc:
            self.syntax(exc)
        markers = self.read_markers(comments)
        sink.markers.extend(markers)
        sink.comments.extend(comments)
        by_line: dict[int, list[str]] = {}
        for ln, c in comments:
            by_line.setdefault(ln, []).append(c)
        rest = []
        for d in decls:
            if isinstance(d, C.TypedefDecl):
                self.typedef(d, scope)
            elif isinstance(d, C.VarDecl):
                self.var(d, scope, sink, _doc_before(by_line, d.line))
            elif isinstance(d, C.FuncDecl):
                fn = self.function(d, scope)
                scope.add(d.name, Sym("func", fn, d.line), self._adder(d.line))
                sink.functions.append(fn)
            else:
                rest.append(d)
        return rest

    def _adder(self, line: int | None) -> Any:
        return lambda msg, _l=None: self.fail(msg, line)

    def typedef(self, d: C.TypedefDecl, scope: Scope) -> None:
        if d.dims:
            self.fail(f"array typedef '{d.name}' is not supported", d.line)
        ti = self.type_info(d.type, scope)
        if ti.kind not in ("int", "bool"):
            self.fail(f"typedef '{d.name}' of {ti.kind} is not supported (only int/bool ranges)",
                      d.line)
        scope.add(d.name, Sym("typedef", None, d.line, ti), self._adder(d.line))

    def var(self, d: C.VarDecl, scope: Scope, sink: _Sink, doc: str = "") -> None:
        ti = self.type_info(d.type, scope)
        line = d.line
        add = self._adder(line)
        if ti.kind == "void":
            self.fail(f"variable '{d.name}' of type void", line)
        if ti.kind == "clock":
            if d.dims:
                self.fail(f"clock array '{d.name}' is not supported (declare the clocks one by one)",
                          line)
            if d.init is not None:
                self.fail(f"clock '{d.name}' with an initialiser is not supported", line)
            if ti.const:
                self.fail(f"const clock '{d.name}'", line)
            c = ClockDecl(d.name, doc, self.origin(line))
            sink.clocks.append(c)
            scope.add(d.name, Sym("clock", c, line), add)
            return
        if ti.kind == "chan":
            if len(d.dims) > 1:
                self.fail(f"multi-dimensional channel array '{d.name}' is not supported", line)
            if d.init is not None:
                self.fail(f"channel '{d.name}' with an initialiser", line)
            size = self.dim_size(d.dims[0], scope, line) if d.dims else None
            ch = ChannelDecl(d.name, "broadcast" in ti.prefixes, "urgent" in ti.prefixes, False,
                             size, doc, self.origin(line))
            sink.channels.append(ch)
            scope.add(d.name, Sym("chan", ch, line), add)
            return
        if "urgent" in ti.prefixes or "broadcast" in ti.prefixes:
            self.fail(f"'urgent'/'broadcast' on '{d.name}', which is not a channel", line)
        if len(d.dims) > 1:
            self.fail(f"multi-dimensional array '{d.name}' is not supported", line)
        size = self.dim_size(d.dims[0], scope, line) if d.dims else None
        if ti.const:
            if d.init is None:
                self.fail(f"constant '{d.name}' has no value", line)
            try:
                if size is None:
                    if isinstance(d.init, list):
                        self.fail(f"constant '{d.name}' is not an array", line)
                    v: Any = self.const_eval(d.init, scope)
                    if ti.kind == "bool":
                        v = int(bool(v))
                    cells = (v,)
                else:
                    if not isinstance(d.init, list) or len(d.init) != size:
                        self.fail(f"constant array '{d.name}[{size}]' needs {size} values", line)
                    v = tuple(self.const_eval(x, scope) for x in d.init)
                    if ti.kind == "bool":
                        v = tuple(int(bool(x)) for x in v)
                    cells = v
            except _NotConst:
                if size is not None or scope.template is None:
                    self.fail(f"constant '{d.name}' depends on a template parameter "
                              "(supported for scalar template constants only)", line)
                self.macro(d, ti, scope)
                return
            if ti.bounded:
                for x in cells:
                    if not ti.lo <= x <= ti.hi:
                        self.fail(f"value {x} of constant '{d.name}' outside its type's range "
                                  f"[{ti.lo}, {ti.hi}]", line)
            k = ConstDecl(d.name, v, doc, self.origin(line))
            sink.consts.append(k)
            scope.add(d.name, Sym("const", k, line, v), add)
            return
        # a bounded integer variable
        init: Any
        try:
            if d.init is None:
                init = 0
                if not ti.lo <= 0 <= ti.hi:
                    self.fail(f"'{d.name}' has no initialiser and 0 is outside its range "
                              f"[{ti.lo}, {ti.hi}]: give an initial value", line)
            elif size is None:
                if isinstance(d.init, list):
                    self.fail(f"'{d.name}' is not an array", line)
                init = self.const_eval(d.init, scope)
                if ti.kind == "bool":
                    init = int(bool(init))
            else:
                if not isinstance(d.init, list) or len(d.init) != size:
                    self.fail(f"array '{d.name}[{size}]' needs {size} initial values", line)
                cells = tuple(self.const_eval(x, scope) for x in d.init)
                if ti.kind == "bool":
                    cells = tuple(int(bool(x)) for x in cells)
                init = cells[0] if len(set(cells)) == 1 else cells
        except _NotConst as nc:
            self.fail(f"the initial value of '{d.name}' depends on template parameter "
                      f"'{nc.name}' (not supported: initial values must be constant)", line)
        sink.pending_ints.append((d.name, ti, init, size, line, doc))
        scope.add(d.name, Sym("int", None, line, (ti.lo, ti.hi, size, ti.kind == "bool")), add)

    def macro(self, d: C.VarDecl, ti: TypeInfo, scope: Scope) -> None:
        conv = _Conv(self, scope, {})
        ir = conv.int(d.init)
        fx = conv.fexpr(d.init)
        scope.add(d.name, Sym("macro", None, d.line, (ir, fx)), self._adder(d.line))

    # ---- functions ----------------------------------------------------------------------
    def function(self, d: C.FuncDecl, scope: Scope) -> FunctionDef:
        return _FunctionBuilder(self, scope, d).build()

    # ---- the whole document -------------------------------------------------------------
    def run(self) -> Network:
        root = self.root
        if root.tag != "nta":
            self.fail(f"root element is <{root.tag}>, not <nta> (not an UPPAAL model)", root.line,
                      "XML")
        for c in root.children:
            if c.tag not in ("declaration", "template", "system", "queries", "instantiation"):
                if c.tag == "imports":
                    self.fail("<imports> (external libraries) is not supported", c.line, "XML")
                self.fail(f"unknown element <{c.tag}> in <nta>", c.line, "XML")
        gsink = _Sink()
        decl = root.find("declaration")
        if decl is not None:
            self.declarations(decl.text, decl.text_line or decl.line, self.glob, gsink)
        self.apply_global_markers(gsink)
        self.flush_ints(gsink, self.glob)
        templates: list[tuple[Template, XNode]] = []
        env_templates = {m["env"] for m in gsink.markers if "input" in m and "env" in m}
        for tn in root.findall("template"):
            t = _TemplateBuilder(self, tn).build()
            templates.append((t, tn))
        # the system definition
        sysnode = root.find("system")
        if sysnode is None:
            self.fail("no <system> element", root.line, "XML")
        self.where = "system definition"
        ssink = _Sink()
        text = sysnode.text
        inst = root.find("instantiation")
        line0 = sysnode.text_line or sysnode.line
        if inst is not None and inst.text.strip():
            text = inst.text + "\n" + text
            line0 = inst.text_line or inst.line
        rest = self.declarations(text, line0, self.glob, ssink, system=True)
        self.apply_global_markers(ssink)
        self.flush_ints(ssink, self.glob)
        gsink.merge(ssink)
        tmap = {t.name: t for t, _ in templates}
        insts: dict[str, tuple[str, tuple[int, ...], int]] = {}
        sysline: C.SystemLine | None = None
        for r in rest:
            if isinstance(r, C.Instantiation):
                if r.template not in tmap:
                    self.fail(f"instantiation of unknown template '{r.template}'", r.line)
                t = tmap[r.template]
                if len(r.args) != len(t.args):
                    self.fail(f"{r.name} = {r.template}(...): {len(r.args)} argument(s), the "
                              f"template takes {len(t.args)}", r.line)
                try:
                    args = tuple(self.const_eval(a, self.glob) for a in r.args)
                except _NotConst as nc:
                    self.fail(f"argument '{nc.name}' of {r.name} is not a constant", r.line)
                if r.name in insts:
                    self.fail(f"process '{r.name}' instantiated twice", r.line)
                insts[r.name] = (r.template, args, r.line)
            elif isinstance(r, C.SystemLine):
                sysline = r
        assert sysline is not None
        if len(sysline.groups) > 1:
            self.fail("process priorities ('<' in the system line) are not supported by tafsm",
                      sysline.line)
        processes: list[Process] = []
        renamed: dict[str, str] = {}
        auto: dict[str, Template] = {}
        for name in sysline.groups[0]:
            if name in insts:
                tname, args, _ = insts[name]
                if tname in env_templates:
                    continue
                processes.append(Process(name, tname, args))
            elif name in tmap:
                if name in env_templates:
                    continue
                t = tmap[name]
                if not t.args:
                    processes.append(Process(name, name, ()))
                    renamed[name] = name + "_tmpl"
                    continue
                auto[name] = t
                count = 1
                for a in t.args:
                    count *= a.hi - a.lo + 1
                if count > 4096:
                    self.fail(f"system {name}: its parameter ranges give {count} processes "
                              "(at most 4096)", sysline.line)
                for vals in product(*[range(a.lo, a.hi + 1) for a in t.args]):
                    processes.append(Process(_auto_name(name, vals), name, tuple(vals)))
            else:
                self.fail(f"'{name}' in the system line is neither a process nor a template",
                          sysline.line)
        # rename templates whose name became a process name (IR names must differ)
        pnames = {p.name for p in processes}
        for t, _ in templates:
            if t.name in pnames and t.name not in renamed:
                renamed[t.name] = t.name + "_tmpl"
        for old, new in renamed.items():
            taken = set(tmap) | {p.name for p in processes}
            while new in taken:
                new += "_"
            renamed[old] = new
        final_templates = []
        for t, _ in templates:
            if t.name in env_templates:
                continue
            if t.name in renamed:
                t = Template(renamed[t.name], t.locations, t.edges, t.initial, t.args, t.clocks,
                             t.ints, t.consts, t.functions, t.doc, t.origin)
            final_templates.append(t)
        processes = [Process(p.name, renamed.get(p.template, p.template), p.args)
                     for p in processes]
        queries = self.queries(root, auto)
        meta = next((m for m in gsink.markers if "network" in m), {})
        name = meta.get("network") or _stem(self.file)
        net = Network(
            name,
            tuple(final_templates),
            tuple(processes),
            tuple(self.clocks),
            tuple(self.ints),
            tuple(self.consts),
            tuple(self.params),
            tuple(self.channels),
            tuple(queries),
            meta.get("time_unit", "s"),
            tuple(self.functions),
            doc=_doc_of(gsink.comments, skip_first=True),
            origin=self.origin(1),
        )
        from ..validate import validate

        problems = validate(net)
        if problems:
            raise ValidationError(problems)
        return net

    def apply_global_markers(self, sink: _Sink) -> None:
        params = {m["param"]: m for m in sink.markers if "param" in m}
        inputs = {m["input"] for m in sink.markers if "input" in m}
        for k in sink.consts:
            if k.name in params:
                m = params.pop(k.name)
                if not isinstance(k.value, int):
                    self.fail(f"parameter '{k.name}' is an array", m["_line"])
                p = ParamDecl(k.name, int(m["lo"]), int(m["hi"]), m.get("default"),
                              str(m.get("unit", "")), k.doc, k.origin)
                self.params.append(p)
                sym = self.glob.syms[k.name]
                self.glob.syms[k.name] = Sym("param", p, sym.line, k.value)
            else:
                self.consts.append(k)
        if params:
            self.fail(f"{MARKER} marker for parameter '{next(iter(params))}', which is not a "
                      "global constant", next(iter(params.values()))["_line"])
        for ch in sink.channels:
            if ch.name in inputs:
                inputs.discard(ch.name)
                ch = ChannelDecl(ch.name, ch.broadcast, ch.urgent, True, ch.size, ch.doc, ch.origin)
                self.glob.syms[ch.name].decl = ch
            self.channels.append(ch)
        self.clocks.extend(sink.clocks)
        self.functions.extend(sink.functions)

    def flush_ints(self, sink: _Sink, scope: Scope, out: list[IntDecl] | None = None) -> list[IntDecl]:
        tuples = {m["var"] for m in sink.markers if m.get("init") == "tuple" and "var" in m}
        res = self.ints if out is None else out
        for name, ti, init, size, line, doc in sink.pending_ints:
            if name in tuples and size is not None and isinstance(init, int):
                init = (init,) * size
            d = IntDecl(name, ti.lo, ti.hi, init, size, doc, self.origin(line))
            res.append(d)
            scope.syms[name].decl = d
        sink.pending_ints.clear()
        return res

    # ---- queries ------------------------------------------------------------------------
    def queries(self, root: XNode, auto: dict[str, Template]) -> list[Query]:
        qs = root.find("queries")
        out: list[Query] = []
        if qs is None:
            return out
        ids: set[str] = set()
        for k, q in enumerate(qs.findall("query"), start=1):
            f = q.find("formula")
            c = q.find("comment")
            formula = (f.text if f is not None else "").strip()
            comment = (c.text if c is not None else "").strip()
            marker: dict[str, Any] = {}
            for m in _MARKER_RE.finditer(comment):
                try:
                    d = json.loads(m.group(1))
                except ValueError:
                    self.fail(f"unreadable {MARKER} marker in a query comment",
                              c.line if c else q.line, "queries")
                if isinstance(d, dict):
                    marker = d
            if "formula" in marker:
                formula = str(marker["formula"])
            if not formula or _only_comment(formula):
                continue
            qid = str(marker.get("id") or _comment_id(comment) or f"Q{k}")
            while qid in ids:
                qid += "_"
            ids.add(qid)
            expected = marker.get("expected", _comment_expected(comment)) if marker else \
                _comment_expected(comment)
            desc = _query_description(comment, qid, bool(marker))
            formula = self.rewrite_query(formula, auto)
            out.append(Query(qid, formula, expected, desc, str(marker.get("kind", "")),
                             self.origin(f.line if f is not None else q.line)))
        return out

    def rewrite_query(self, formula: str, auto: dict[str, Template]) -> str:
        """Replace typedef names in quantifier types (``forall (i : id_t)``) by the explicit
        range ``int[lo,hi]``: the query language has no typedefs.  Everything else (``T(1).l``,
        quantifiers, ``and``/``or``/``imply``) is left to the query parser.  The text is
        scanned with the language's lexer (token columns), never with regular expressions."""
        tds = {n: s.info for n, s in self.glob.syms.items() if s.kind == "typedef"}
        if not tds:
            return formula
        flat = formula.replace("\r", " ").replace("\n", " ")
        try:
            toks = tokenize(flat)
        except C.CSyntaxError:
            return formula  # the query parser reports it, with the column
        edits: list[tuple[int, int, str]] = []
        for k in range(len(toks) - 5):
            q, lp, _v, colon, ty, rp = toks[k:k + 6]
            if (q.kind == "id" and q.text in ("forall", "exists", "sum") and lp.text == "("
                    and _v.kind == "id" and colon.text == ":" and ty.kind == "id"
                    and ty.text in tds and rp.text == ")"):
                ti = tds[ty.text]
                edits.append((ty.col - 1, ty.col - 1 + len(ty.text), f"int[{ti.lo},{ti.hi}]"))
        for start, end, text in reversed(edits):
            formula = formula[:start] + text + formula[end:]
        return formula


class _NotConst(Exception):
    def __init__(self, name: str):
        self.name = name


@dataclass
class _Sink:
    clocks: list[ClockDecl] = field(default_factory=list)
    pending_ints: list[tuple[str, TypeInfo, Any, int | None, int, str]] = field(default_factory=list)
    consts: list[ConstDecl] = field(default_factory=list)
    channels: list[ChannelDecl] = field(default_factory=list)
    functions: list[FunctionDef] = field(default_factory=list)
    markers: list[dict[str, Any]] = field(default_factory=list)
    comments: list[tuple[int, str]] = field(default_factory=list)

    def merge(self, o: _Sink) -> None:
        self.markers.extend(o.markers)


def _auto_name(t: str, vals: tuple[int, ...]) -> str:
    if len(vals) == 1:
        return f"{t}{vals[0]}".replace("-", "m")
    return t + "".join(f"_{v}" for v in vals).replace("-", "m")


def _stem(filename: str) -> str:
    base = os.path.splitext(os.path.basename(filename))[0] if filename and not filename.startswith("<") \
        else "uppaal"
    s = re.sub(r"[^A-Za-z0-9_-]", "_", base) or "uppaal"
    if not re.match(r"[A-Za-z_]", s):
        s = "m_" + s
    from ..names import RESERVED

    if s.replace("-", "_") in RESERVED:
        s += "_model"
    return s


def _comment_body(c: str) -> str:
    return c[2:].strip() if c.startswith("//") else c[2:-2].strip()


def _doc_of(comments: list[tuple[int, str]], skip_first: bool = False) -> str:
    """The element's documentation: its ``// about: ...`` comment lines."""
    lines = []
    for _, c in comments:
        for ln in _comment_body(c).splitlines():
            ln = ln.strip().lstrip("*").strip()
            if ln.startswith("about:"):
                lines.append(ln[6:].strip())
    return "\n".join(lines)


def _doc_before(by_line: dict[int, list[str]], line: int) -> str:
    """``// doc: ...`` comment lines directly above ``line`` (a declaration's doc)."""
    out: list[str] = []
    k = line - 1
    while k in by_line:
        texts = [_comment_body(c) for c in by_line[k]]
        docs = [t[4:].strip() for t in texts if t.startswith("doc:")]
        if not docs or len(docs) != len(texts):
            break
        out[:0] = docs
        k -= 1
    return "\n".join(out)


def _query_description(comment: str, qid: str, generated: bool) -> str:
    lines = [ln for ln in comment.splitlines() if MARKER not in ln]
    if generated:  # written by tafsm: drop the lines it generated
        lines = [ln for ln in lines if not ln.startswith(("Expected:", "Bounded response ("))]
        if lines:
            lines[0] = re.sub(r"^" + re.escape(qid) + r"(\s*\([^)]*\))?:?\s*", "", lines[0])
    return "\n".join(lines).strip()


def _only_comment(s: str) -> bool:
    s = s.strip()
    while s:
        if s.startswith("//"):
            nl = s.find("\n")
            s = "" if nl < 0 else s[nl + 1:].strip()
        elif s.startswith("/*"):
            end = s.find("*/")
            s = "" if end < 0 else s[end + 2:].strip()
        else:
            return False
    return True


def _comment_id(comment: str) -> str | None:
    """A leading requirement id such as ``S1:`` or ``REQ-3:`` (with a digit, or all capitals)."""
    m = re.match(r"\s*([A-Za-z][A-Za-z0-9_.\-]*)\s*[:\]\)]", comment)
    if m and len(m.group(1)) <= 40:
        ident = m.group(1)
        if any(ch.isdigit() for ch in ident) or ident.isupper():
            return ident
    return None


def _comment_expected(comment: str) -> str | None:
    c = comment.lower()
    m = re.search(r"expect(?:ed|s)?\s*(?:outcome|result)?\s*[:=]?\s*(holds|fails|true|false|"
                  r"satisfied|not satisfied|unsatisfied|violated)", c)
    if not m:
        if re.search(r"\b(should|must) (not )?(be )?(hold|satisfied)", c):
            return "fails" if re.search(r"\b(should|must) not", c) else "holds"
        return None
    v = m.group(1)
    return "holds" if v in ("holds", "true", "satisfied") else "fails"


# --------------------------------------------------------------------------------------------
# expressions: parse tree -> IR (labels) and -> function language


_CMP_OPS = ("<", "<=", "==", "!=", ">=", ">")
_COMPOUND_IR = {"+=": "+", "-=": "-", "*=": "*", "/=": "/", "%=": "%"}


class _Conv:
    """Converts label expressions of one template (or the global scope) into IR nodes."""

    def __init__(self, imp: _Importer, scope: Scope, bound: dict[str, int]):
        self.imp = imp
        self.scope = scope
        self.bound = dict(bound)

    def fail(self, msg: str, e: Any) -> Any:
        self.imp.fail(msg, getattr(e, "line", None))

    def sym(self, name: str, e: Any) -> Sym:
        if name in self.bound:
            return Sym("bound", None, None, self.bound[name])
        s = self.scope.get(name)
        if s is None:
            self.fail(f"undeclared name '{name}'", e)
        return s  # type: ignore[return-value]

    def is_clock(self, e: Any) -> bool:
        return isinstance(e, C.Name) and e.id not in self.bound and \
            (s := self.scope.get(e.id)) is not None and s.kind == "clock"

    def mentions_clock(self, e: Any) -> bool:
        if isinstance(e, C.Name):
            return self.is_clock(e)
        if isinstance(e, C.Prime):
            return True
        for v in getattr(e, "__dict__", {}).values():
            if isinstance(v, list):
                if any(self.mentions_clock(x) for x in v if hasattr(x, "__dict__")):
                    return True
            elif hasattr(v, "__dict__") and not isinstance(v, C.TypeSpec) and self.mentions_clock(v):
                return True
        return False

    def check_prime(self, e: Any) -> None:
        if isinstance(e, C.Prime):
            self.fail("clock rates x' (stopwatches) are not supported by tafsm", e)
        for v in getattr(e, "__dict__", {}).values():
            if isinstance(v, list):
                for x in v:
                    if hasattr(x, "__dict__"):
                        self.check_prime(x)
            elif hasattr(v, "__dict__") and not isinstance(v, C.TypeSpec):
                self.check_prime(v)

    # ---- integers -----------------------------------------------------------------------
    def int(self, e: Any) -> IntExpr:
        if isinstance(e, C.Num):
            return IntConst(e.value)
        if isinstance(e, C.BoolLit):
            return IntConst(int(e.value))
        if isinstance(e, C.Name):
            s = self.sym(e.id, e)
            if s.kind == "bound":
                return IntConst(s.info)
            if s.kind == "int":
                if s.info[2] is not None:
                    self.fail(f"array '{e.id}' used without an index", e)
                return Ref(e.id, "int")
            if s.kind == "const":
                if not isinstance(s.info, int):
                    self.fail(f"array '{e.id}' used without an index", e)
                return Ref(e.id, "const")
            if s.kind == "param":
                return Ref(e.id, "param")
            if s.kind == "arg":
                return Ref(e.id, "arg")
            if s.kind == "macro":
                return s.info[0]
            if s.kind == "clock":
                self.fail(f"clock '{e.id}' used as an integer (only 'x ~ c' comparisons and "
                          "resets are supported)", e)
            self.fail(f"'{e.id}' ({s.kind}) is not an integer", e)
        if isinstance(e, C.IndexE) and isinstance(e.base, C.Name):
            s = self.sym(e.base.id, e)
            if s.kind == "int" and s.info[2] is not None:
                return Index(Ref(e.base.id, "int"), self.int(e.index))
            if s.kind == "const" and isinstance(s.info, tuple):
                return Index(Ref(e.base.id, "const"), self.int(e.index))
            if s.kind == "clock":
                self.fail(f"'{e.base.id}' is a clock, not an array", e)
            if s.kind in ("int", "const"):
                self.fail(f"'{e.base.id}' is not an array", e)
        if isinstance(e, C.Unary) and e.op == "-":
            return Neg(self.int(e.arg))
        if isinstance(e, C.Unary) and e.op == "+":
            return self.int(e.arg)
        if isinstance(e, C.Binary) and e.op in ("+", "-", "*", "/", "%"):
            return BinOp(e.op, self.int(e.left), self.int(e.right))
        if isinstance(e, C.Quant) and e.kind == "sum":
            vals = self.quant_range(e)
            out: IntExpr | None = None
            for v in vals:
                b = _Conv(self.imp, self.scope, {**self.bound, e.var: v}).int(e.body)
                out = b if out is None else BinOp("+", out, b)
            return out if out is not None else IntConst(0)
        if isinstance(e, (C.Member, C.Deadlock)):
            self.fail(f"'{self.imp._text(e)}' is only allowed in queries", e)
        if self.mentions_clock(e):
            self.fail(f"clock in '{self.imp._text(e)}' (only 'x ~ c' comparisons and resets "
                      "are supported)", e)
        return CInt(self.fexpr(e))

    def quant_range(self, e: C.Quant) -> range:
        ti = self.imp.type_info(e.type, self.scope)
        if ti.kind not in ("int", "bool") or not ti.bounded:
            self.fail(f"{e.kind} over '{C.print_type(e.type)}', which is not a bounded range", e)
        if ti.hi - ti.lo + 1 > 4096:
            self.fail(f"{e.kind} over {ti.hi - ti.lo + 1} values (at most 4096 are expanded)", e)
        return range(ti.lo, ti.hi + 1)

    # ---- conditions ---------------------------------------------------------------------
    def bool(self, e: Any) -> BoolExpr:
        if isinstance(e, C.BoolLit):
            return TRUE if e.value else FALSE
        if isinstance(e, C.Binary) and e.op == "&&":
            return And(self.bool(e.left), self.bool(e.right))
        if isinstance(e, C.Binary) and e.op == "||":
            return Or(self.bool(e.left), self.bool(e.right))
        if isinstance(e, C.Binary) and e.op == "imply":
            return Or(Not(self.bool(e.left)), self.bool(e.right))
        if isinstance(e, C.Unary) and e.op == "!":
            return Not(self.bool(e.arg))
        if isinstance(e, C.Binary) and e.op in _CMP_OPS:
            if self.mentions_clock(e.left) or self.mentions_clock(e.right):
                return self.clock_cmp(e)
            return Cmp(e.op, self.int(e.left), self.int(e.right))
        if isinstance(e, C.Quant) and e.kind in ("forall", "exists"):
            parts = [_Conv(self.imp, self.scope, {**self.bound, e.var: v}).bool(e.body)
                     for v in self.quant_range(e)]
            if e.kind == "forall":
                return And(*parts) if parts else TRUE
            return Or(*parts) if parts else FALSE
        if isinstance(e, (C.Deadlock, C.Member)):
            self.fail(f"'{self.imp._text(e)}' is only allowed in queries", e)
        if isinstance(e, (C.Name, C.IndexE, C.Num)) or (isinstance(e, C.Binary) and
                                                        e.op in ("+", "-", "*", "/", "%")):
            return Cmp("!=", self.int(e), IntConst(0))
        if self.mentions_clock(e):
            self.fail(f"clock in '{self.imp._text(e)}' (not a simple clock constraint)", e)
        return CBool(self.fexpr(e))

    def clock_term(self, e: Any) -> tuple[str, str | None] | None:
        if self.is_clock(e):
            return (e.id, None)
        if isinstance(e, C.Binary) and e.op == "-" and self.is_clock(e.left) and self.is_clock(e.right):
            return (e.left.id, e.right.id)
        return None

    def clock_cmp(self, e: C.Binary) -> BoolExpr:
        op = e.op
        lt, rt = self.clock_term(e.left), self.clock_term(e.right)
        if lt is not None and rt is not None:
            if lt[1] is None and rt[1] is None:  # x op y  ->  x - y op 0
                return self._cc(lt[0], rt[0], op, IntConst(0), e)
            self.fail(f"clock constraint '{self.imp._text(e)}' is not of the form 'x - y ~ c'", e)
        if lt is None and rt is not None:
            flip = {"<": ">", "<=": ">=", "==": "==", "!=": "!=", ">=": "<=", ">": "<"}
            lt, op, bound_e = rt, flip[op], e.left
        elif lt is not None:
            bound_e = e.right
        else:
            self.fail(f"clock constraint '{self.imp._text(e)}' is not of the form 'x ~ c' or "
                      "'x - y ~ c'", e)
        if op == "!=":
            self.fail(f"'{self.imp._text(e)}': a clock disequality is a disjunction, which "
                      "guards and invariants cannot hold", e)
        if self.mentions_clock(bound_e):
            self.fail(f"clock constraint '{self.imp._text(e)}' is not of the form 'x ~ c'", e)
        b = self.int(bound_e)
        if any(isinstance(n, (CInt, CBool)) for n in walk(b)) or _has_ext(b):
            self.fail(f"the bound of clock constraint '{self.imp._text(e)}' uses a function or an "
                      "operator outside + - * / % (not supported in clock bounds)", e)
        return self._cc(lt[0], lt[1], op, b, e)

    def _cc(self, x: str, y: str | None, op: str, b: IntExpr, e: Any) -> ClockConstraint:
        return ClockConstraint(ClockRef(x), ClockRef(y) if y else None, op, b)

    # ---- the function language (at model scope, or inside a function) -------------------
    def fexpr(self, e: Any, fb: _FunctionBuilder | None = None) -> FExpr:
        line = getattr(e, "line", None)
        if isinstance(e, C.Num):
            return FNum(e.value)
        if isinstance(e, C.BoolLit):
            return FNum(int(e.value))
        if isinstance(e, C.Name):
            if e.id in self.bound:
                return FNum(self.bound[e.id])
            if fb is not None:
                loc = fb.lookup(e.id)
                if loc is not None:
                    return loc
            s = self.sym(e.id, e)
            if s.kind == "bound":
                return FNum(s.info)
            if s.kind == "int":
                return FModel(e.id, "var")
            if s.kind in ("const", "param", "arg"):
                return FModel(e.id, "value")
            if s.kind == "macro":
                return s.info[1]
            if s.kind == "clock":
                who = f"function {fb.d.name}" if fb is not None else "expression"
                self.fail(f"{who} reads clock '{e.id}' (functions run on the discrete state and "
                          "may not touch clocks)", e)
            self.fail(f"'{e.id}' ({s.kind}) is not a value", e)
        if isinstance(e, C.IndexE):
            if not isinstance(e.base, C.Name):
                self.fail(f"'{self.imp._text(e)}': only a named array can be indexed "
                          "(multi-dimensional arrays are not supported)", e)
            base = self.fexpr(e.base, fb) if (fb is not None and fb.lookup(e.base.id) is not None) \
                else None
            if base is None:
                s = self.sym(e.base.id, e)
                if s.kind == "int" and s.info[2] is not None:
                    base = FModel(e.base.id, "var")
                elif s.kind == "const" and isinstance(s.info, tuple):
                    base = FModel(e.base.id, "value")
                elif s.kind == "clock":
                    self.fail(f"'{e.base.id}' is a clock", e)
                else:
                    self.fail(f"'{e.base.id}' is not an array", e)
            elif not (isinstance(base, FLocal) and base.type.size is not None):
                self.fail(f"'{e.base.id}' is not an array", e)
            return FIndex(base, self.fexpr(e.index, fb))  # type: ignore[arg-type]
        if isinstance(e, C.Unary):
            return FUn(e.op, self.fexpr(e.arg, fb))
        if isinstance(e, C.Binary):
            if e.op == "imply":
                return FBin("||", FUn("!", self.fexpr(e.left, fb)), self.fexpr(e.right, fb))
            return FBin(e.op, self.fexpr(e.left, fb), self.fexpr(e.right, fb))
        if isinstance(e, C.Ternary):
            return FCond(self.fexpr(e.cond, fb), self.fexpr(e.then, fb), self.fexpr(e.other, fb))
        if isinstance(e, (C.AssignE, C.IncDec)):
            tgt = e.target
            self.check_lvalue(tgt, fb)
            t = self.fexpr(tgt, fb)
            if isinstance(e, C.IncDec):
                return FIncDec(e.op, e.prefix, t)
            return FAssign(e.op, t, self.fexpr(e.value, fb))
        if isinstance(e, C.CallE):
            if not isinstance(e.func, C.Name):
                self.fail(f"'{self.imp._text(e)}' is not a function call", e)
            name = e.func.id
            if fb is not None and name == fb.d.name:
                self.fail(f"recursive call of function {name} is not supported (functions must "
                          "terminate)", e)
            s = self.scope.get(name)
            if s is None or s.kind != "func":
                if s is None and name in _BUILTINS:
                    self.fail(f"built-in function {name}() is not supported by tafsm", e)
                self.fail(f"'{name}' is not a function" if s else f"undeclared function '{name}'",
                          e)
            fn: FunctionDef = s.decl
            if len(e.args) != len(fn.params):
                self.fail(f"{name}() takes {len(fn.params)} argument(s), {len(e.args)} given", e)
            args = []
            for p, a in zip(fn.params, e.args):
                if p.type.size is not None:
                    fa = self.fexpr(a, fb) if not isinstance(a, C.Name) else self.array_arg(a, fb)
                    args.append(fa)
                    continue
                if p.ref:
                    self.check_lvalue(a, fb)
                args.append(self.fexpr(a, fb))
            return FCall(fn, args)
        if isinstance(e, C.Quant):
            vals = self.quant_range(e)
            parts = [_Conv(self.imp, self.scope, {**self.bound, e.var: v}).fexpr(e.body, fb)
                     for v in vals]
            op = {"forall": "&&", "exists": "||", "sum": "+"}[e.kind]
            if not parts:
                return FNum(1 if e.kind == "forall" else 0)
            out = parts[0]
            for p in parts[1:]:
                out = FBin(op, out, p)
            return out
        if isinstance(e, C.Prime):
            self.fail("clock rates x' (stopwatches) are not supported by tafsm", e)
        if isinstance(e, (C.Member, C.Deadlock)):
            self.fail(f"'{self.imp._text(e)}' is only allowed in queries", e)
        self.fail(f"unsupported expression '{self.imp._text(e)}'", e)
        raise AssertionError(line)

    def array_arg(self, a: C.Name, fb: _FunctionBuilder | None) -> FExpr:
        if fb is not None:
            loc = fb.lookup(a.id)
            if loc is not None:
                return loc
        s = self.sym(a.id, a)
        if s.kind == "int" and s.info[2] is not None:
            return FModel(a.id, "var")
        if s.kind == "const" and isinstance(s.info, tuple):
            return FModel(a.id, "value")
        self.fail(f"'{a.id}' is not an array", a)
        raise AssertionError

    def check_lvalue(self, t: Any, fb: _FunctionBuilder | None) -> None:
        root = t
        while isinstance(root, C.IndexE):
            root = root.base
        if not isinstance(root, C.Name):
            self.fail(f"'{self.imp._text(t)}' cannot be assigned", t)
        if fb is not None and fb.lookup(root.id) is not None:
            loc = fb.lookup(root.id)
            if fb.is_const(root.id):
                self.fail(f"assignment to constant '{root.id}'", t)
            if isinstance(loc, FNum):
                self.fail(f"assignment to '{root.id}'", t)
            return
        s = self.sym(root.id, t)
        if s.kind == "int":
            return
        if s.kind == "clock":
            if fb is not None:
                self.fail(f"function {fb.d.name} assigns clock {root.id} (functions run on the "
                          "discrete state and may not touch clocks)", t)
            self.fail(f"clock '{root.id}' assigned inside an expression", t)
        what = {"const": "constant", "param": "parameter", "arg": "template parameter",
                "macro": "constant", "bound": "select/quantifier variable"}.get(s.kind, s.kind)
        self.fail(f"assignment to {what} '{root.id}'", t)

    # ---- updates ------------------------------------------------------------------------
    def update(self, e: Any) -> Assign | Reset | Effect:
        self.check_prime(e)
        if isinstance(e, C.AssignE) and self.is_clock(e.target):
            if e.op != "=":
                self.fail(f"'{self.imp._text(e)}': a clock can only be reset ('x = c')", e)
            if self.mentions_clock(e.value):
                self.fail(f"'{self.imp._text(e)}': a clock can only be reset to an integer "
                          "(clock copies are not supported)", e)
            v = self.int(e.value)
            if _has_ext(v):
                self.fail(f"'{self.imp._text(e)}': a clock reset value must be a simple "
                          "integer expression", e)
            return Reset(e.target.id, v)
        if self.mentions_clock(e):
            self.fail(f"clock in update '{self.imp._text(e)}' (clocks can only be reset "
                      "with 'x = c')", e)
        simple = self._simple_target(e.target) if isinstance(e, (C.AssignE, C.IncDec)) else None
        if simple is not None:
            tgt = simple
            if isinstance(e, C.IncDec):
                val: IntExpr = BinOp("+" if e.op == "++" else "-", tgt, IntConst(1))
            elif e.op == "=":
                val = self.int(e.value)
            elif e.op in _COMPOUND_IR:
                val = BinOp(_COMPOUND_IR[e.op], tgt, self.int(e.value))
            else:
                val = CInt(FBin(e.op[:-1], self.fexpr(e.target), self.fexpr(e.value)))
            if not _impure(val):
                return Assign(tgt, val)
        fx = self.fexpr(e)
        return Effect(CStmt(fx))

    def _simple_target(self, t: Any) -> Ref | Index | None:
        if isinstance(t, C.Name):
            if t.id in self.bound:
                return None
            s = self.scope.get(t.id)
            if s is not None and s.kind == "int" and s.info[2] is None:
                return Ref(t.id, "int")
            if s is not None and s.kind != "int":
                self.check_lvalue(t, None)
            return None
        if isinstance(t, C.IndexE) and isinstance(t.base, C.Name):
            s = self.scope.get(t.base.id)
            if s is not None and s.kind == "int" and s.info[2] is not None:
                idx = self.int(t.index)
                if _impure(idx):
                    return None
                return Index(Ref(t.base.id, "int"), idx)
        return None


_BUILTINS = {"abs", "fabs", "fmod", "fma", "fmax", "fmin", "fdim", "exp", "exp2", "expm1", "ln",
             "log", "log10", "log2", "log1p", "pow", "sqrt", "cbrt", "hypot", "sin", "cos", "tan",
             "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
             "erf", "erfc", "tgamma", "lgamma", "ceil", "floor", "trunc", "round", "fint",
             "ldexp", "ilogb", "logb", "nextafter", "copysign", "signbit", "random",
             "random_normal", "random_poisson", "random_arcsine", "random_beta", "random_gamma",
             "random_tri", "random_weibull", "fpclassify", "isfinite", "isinf", "isnan",
             "isnormal", "sgn", "min", "max"}


def _has_ext(e: Expr) -> bool:
    return any(isinstance(n, (CInt, CBool)) for n in _walk_all(e))


def _walk_all(e: Expr) -> Iterable[Expr]:
    yield from walk(e)


def _impure(e: Expr) -> bool:
    return any(isinstance(n, (CInt, CBool)) and writes_model(n.expr) for n in _walk_all(e))


# --------------------------------------------------------------------------------------------
# functions


class _FunctionBuilder:
    def __init__(self, imp: _Importer, scope: Scope, d: C.FuncDecl):
        self.imp = imp
        self.scope = scope
        self.d = d
        self.frames: list[dict[str, tuple[FExpr, bool]]] = [{}]
        self.nslots = 0
        self.conv = _Conv(imp, scope, {})

    def fail(self, msg: str, line: int | None) -> Any:
        self.imp.fail(f"function {self.d.name}: {msg}", line)

    def lookup(self, name: str) -> FExpr | None:
        for f in reversed(self.frames):
            if name in f:
                return f[name][0]
        return None

    def is_const(self, name: str) -> bool:
        for f in reversed(self.frames):
            if name in f:
                return f[name][1]
        return False

    def ftype(self, t: C.TypeSpec, dims: list[Any], line: int | None, what: str) -> FType:
        ti = self.imp.type_info(t, self.scope)
        if ti.kind in ("clock", "chan"):
            self.fail(f"{what} of type {ti.kind} is not supported", line)
        if len(dims) > 1:
            self.fail(f"multi-dimensional array {what} is not supported", line)
        size = self.imp.dim_size(dims[0], self.scope, line) if dims else None
        if ti.kind == "void":
            return FType("void", 0, 0, None)
        return FType(ti.kind, ti.lo, ti.hi, size)

    def alloc(self, name: str, t: FType, ref: bool, const: bool, line: int | None) -> int:
        if name in self.frames[-1]:
            self.fail(f"'{name}' declared twice in one block", line)
        slot = self.nslots
        self.nslots += 1 if (ref or t.size is None) else t.size
        self.frames[-1][name] = (FLocal(name, slot, t, ref), const)
        return slot

    def build(self) -> FunctionDef:
        d = self.d
        ret = self.ftype(d.ret, [], d.line, "return type")
        params = []
        for p in d.params:
            t = self.ftype(p.type, p.dims, p.line, f"parameter '{p.name}'")
            if t.kind == "void":
                self.fail(f"parameter '{p.name}' of type void", p.line)
            if p.ref and t.size is not None:
                self.fail(f"array parameter '{p.name}' by reference is not supported (pass it by "
                          "value)", p.line)
            const = "const" in p.type.prefixes
            slot = self.alloc(p.name, t, p.ref, const, p.line)
            params.append(FParam(p.name, slot, t, p.ref))
        body = self.block(d.body, new_scope=False)
        self._check_returns(body, ret)
        return FunctionDef(d.name, self.scope.template, ret, params, body, self.nslots, d.line,
                           self.imp.file)

    def _check_returns(self, s: Any, ret: FType) -> None:
        if isinstance(s, SReturn):
            if ret.kind == "void" and s.value is not None:
                self.fail("a void function returns a value", s.line)
            if ret.kind != "void" and s.value is None:
                self.fail("'return;' without a value in a non-void function", s.line)
        for attr in ("items",):
            for x in getattr(s, attr, ()):
                self._check_returns(x, ret)
        for attr in ("then", "other", "body"):
            x = getattr(s, attr, None)
            if x is not None:
                self._check_returns(x, ret)

    # ---- statements ---------------------------------------------------------------------
    def expr(self, e: Any) -> FExpr:
        self.conv.check_prime(e)
        return self.conv.fexpr(e, self)

    def block(self, b: C.Block, new_scope: bool = True) -> SBlock:
        if new_scope and b.line >= 0:
            self.frames.append({})
        items: list[Any] = []
        for s in b.items:
            if isinstance(s, C.Block) and s.line < 0:  # 'int a, b;': same block, one by one
                for x in s.items:
                    items.append(self.stmt(x, items))
                continue
            items.append(self.stmt(s, items))
        if new_scope and b.line >= 0:
            self.frames.pop()
        return SBlock(tuple(items), abs(b.line))

    def stmt(self, s: Any, before: list[Any]) -> Any:
        if isinstance(s, C.Block):
            if s.line < 0:  # several declarations in one statement: same scope
                parts = [self.stmt(x, before) for x in s.items]
                return SBlock(tuple(parts), -s.line) if len(parts) != 1 else parts[0]
            return self.block(s)
        if isinstance(s, C.LocalDecl):
            d = s.decl
            t = self.ftype(d.type, d.dims, d.line, f"local '{d.name}'")
            if t.kind == "void":
                self.fail(f"local '{d.name}' of type void", d.line)
            init: Any = None
            if d.init is not None:
                if t.size is not None:
                    if not isinstance(d.init, list) or len(d.init) != t.size:
                        self.fail(f"array '{d.name}[{t.size}]' needs {t.size} initial values", d.line)
                    init = tuple(self.expr(x) for x in d.init)
                else:
                    if isinstance(d.init, list):
                        self.fail(f"'{d.name}' is not an array", d.line)
                    init = self.expr(d.init)
            elif not t.lo <= 0 <= t.hi:
                self.fail(f"local '{d.name}' has no initialiser and 0 is outside its range "
                          f"[{t.lo}, {t.hi}]", d.line)
            slot = self.alloc(d.name, t, False, "const" in d.type.prefixes, d.line)
            return SLocal(d.name, slot, t, init, d.line)
        if isinstance(s, C.ExprStmt):
            return SExpr(self.expr(s.expr), s.line)
        if isinstance(s, C.Empty):
            return SBlock((), s.line)
        if isinstance(s, C.Return):
            return SReturn(None if s.value is None else self.expr(s.value), s.line)
        if isinstance(s, C.If):
            c = self.expr(s.cond)
            t = self.sub(s.then)
            o = self.sub(s.other) if s.other is not None else None
            return SIf(c, t, o, s.line)
        if isinstance(s, C.While):
            c = self.expr(s.cond)
            body = self.sub(s.body)
            bound = self._static_bound(None, c, None, body, before)
            return SWhile(c, body, bound, s.line)
        if isinstance(s, C.DoWhile):
            body = self.sub(s.body)
            c = self.expr(s.cond)
            b = self._static_bound(None, c, None, body, before)
            return SDo(body, c, None if b is None else b + 1, s.line)
        if isinstance(s, C.For):
            init = self.expr(s.init) if s.init is not None else None
            cond = self.expr(s.cond) if s.cond is not None else None
            step = self.expr(s.step) if s.step is not None else None
            body = self.sub(s.body)
            bound = self._static_bound(init, cond, step, body, before)
            return SFor(init, cond, step, body, bound, s.line)
        if isinstance(s, C.ForRange):
            ti = self.imp.type_info(s.type, self.scope)
            if ti.kind not in ("int", "bool") or not ti.bounded:
                self.fail(f"for ({s.var} : {C.print_type(s.type)}) needs a bounded range", s.line)
            self.frames.append({})
            slot = self.alloc(s.var, FType("int", ti.lo, ti.hi), False, True, s.line)
            body = self.sub(s.body)
            self.frames.pop()
            return SRange(s.var, slot, ti.lo, ti.hi, body, s.line)
        self.fail(f"unsupported statement {type(s).__name__}", getattr(s, "line", None))

    def sub(self, s: Any) -> SBlock:
        if isinstance(s, C.Block) and s.line >= 0:
            return self.block(s)
        self.frames.append({})
        out = self.stmt(s, [])
        self.frames.pop()
        return out if isinstance(out, SBlock) else SBlock((out,), getattr(s, "line", 0))

    # ---- static loop bounds --------------------------------------------------------------
    def _interval(self, e: FExpr) -> tuple[int, int] | None:
        if isinstance(e, FNum):
            return e.value, e.value
        if isinstance(e, FLocal):
            return e.type.lo, e.type.hi
        if isinstance(e, FModel):
            s = self.scope.get(e.name)
            if s is None:
                return None
            if s.kind == "int" and s.info[2] is None:
                return s.info[0], s.info[1]
            if s.kind == "const" and isinstance(s.info, int):
                return s.info, s.info
            if s.kind == "param":
                return s.decl.lo, s.decl.hi
            if s.kind == "arg":
                return s.decl.lo, s.decl.hi
            return None
        if isinstance(e, FIndex):
            b = e.base
            if isinstance(b, FLocal):
                return b.type.lo, b.type.hi
            s = self.scope.get(b.name)
            if s is not None and s.kind == "int":
                return s.info[0], s.info[1]
            if s is not None and s.kind == "const" and isinstance(s.info, tuple):
                return min(s.info), max(s.info)
            return None
        if isinstance(e, FBin) and e.op in ("+", "-", "*", "/", "%", "<?", ">?"):
            a, b = self._interval(e.left), self._interval(e.right)
            if a is None or b is None:
                return None
            lo, hi = iv_arith(e.op, a, b)  # the shared interval arithmetic (C division)
            return None if lo is None or hi is None else (lo, hi)
        if isinstance(e, FUn) and e.op == "-":
            a = self._interval(e.arg)
            return None if a is None else iv_neg(a)  # type: ignore[return-value]
        return None

    def _writes_slot(self, x: Any, slot: int) -> bool:
        """Does statement/expression ``x`` assign local ``slot`` (or pass it by reference)?"""
        if x is None:
            return False
        if isinstance(x, FExpr):
            if isinstance(x, (FAssign, FIncDec)):
                r = x.target
                while isinstance(r, FIndex):
                    r = r.base
                if isinstance(r, FLocal) and r.slot == slot and not r.ref:
                    return True
            if isinstance(x, FCall):
                for p, a in zip(x.fn.params, x.args):
                    if p.ref and isinstance(a, FLocal) and a.slot == slot:
                        return True
            return any(self._writes_slot(c, slot) for c in x.children())
        if isinstance(x, SBlock):
            return any(self._writes_slot(c, slot) for c in x.items)
        if isinstance(x, SLocal):
            if x.slot == slot:
                return True
            inits = x.init if isinstance(x.init, tuple) else (x.init,)
            return any(self._writes_slot(i, slot) for i in inits)
        if isinstance(x, SExpr):
            return self._writes_slot(x.expr, slot)
        if isinstance(x, SReturn):
            return self._writes_slot(x.value, slot)
        if isinstance(x, SIf):
            return any(self._writes_slot(c, slot) for c in (x.cond, x.then, x.other))
        if isinstance(x, (SWhile, SDo)):
            return self._writes_slot(x.cond, slot) or self._writes_slot(x.body, slot)
        if isinstance(x, SFor):
            return any(self._writes_slot(c, slot) for c in (x.init, x.cond, x.step, x.body))
        if isinstance(x, SRange):
            return x.slot == slot or self._writes_slot(x.body, slot)
        return True  # unknown: assume the worst

    def _step(self, e: FExpr | None, slot: int) -> int | None:
        """+k / -k when ``e`` is ``v++``, ``++v``, ``v += k``, ``v = v + k`` (and minus)."""
        if isinstance(e, FIncDec) and isinstance(e.target, FLocal) and e.target.slot == slot:
            return 1 if e.op == "++" else -1
        if isinstance(e, FAssign) and isinstance(e.target, FLocal) and e.target.slot == slot:
            if e.op in ("+=", "-=") and isinstance(e.value, FNum):
                return e.value.value if e.op == "+=" else -e.value.value
            if e.op == "=" and isinstance(e.value, FBin) and e.value.op in ("+", "-") and \
                    isinstance(e.value.left, FLocal) and e.value.left.slot == slot and \
                    isinstance(e.value.right, FNum):
                k = e.value.right.value
                return k if e.value.op == "+" else -k
        return None

    def _init_value(self, e: Any, slot: int) -> int | None:
        if isinstance(e, FAssign) and e.op == "=" and isinstance(e.target, FLocal) and \
                e.target.slot == slot:
            iv = self._interval(e.value)
            return iv[0] if iv is not None and iv[0] == iv[1] else None
        return None

    def _static_bound(self, init: FExpr | None, cond: FExpr | None, step: FExpr | None,
                      body: SBlock, before: list[Any]) -> int | None:
        if not (isinstance(cond, FBin) and cond.op in ("<", "<=", "!=", ">", ">=") and
                isinstance(cond.left, FLocal) and not cond.left.ref and cond.left.type.size is None):
            return None
        v = cond.left
        slot = v.slot
        if self._writes_slot(cond.right, slot):
            return None
        lim = self._interval(cond.right)
        if lim is None:
            return None
        # where does v start?
        start: int | None = None
        if init is not None:
            start = self._init_value(init, slot)
        else:
            for prev in reversed(before):
                if isinstance(prev, SLocal) and prev.slot == slot:
                    if prev.init is None:
                        start = 0
                    elif not isinstance(prev.init, tuple):
                        iv = self._interval(prev.init)
                        start = iv[0] if iv is not None and iv[0] == iv[1] else None
                    break
                if isinstance(prev, SExpr) and self._init_value(prev.expr, slot) is not None:
                    start = self._init_value(prev.expr, slot)
                    break
                if self._writes_slot(prev, slot):
                    return None
        if start is None:
            return None
        # how does v change per iteration?
        if step is not None:
            k = self._step(step, slot)  # type: ignore[assignment]
            if k is None or self._writes_slot(body, slot):
                return None
        else:
            steps = [self._step(s.expr, slot) for s in body.items if isinstance(s, SExpr)]
            steps = [k for k in steps if k is not None]
            if len(steps) != 1:
                return None
            k = steps[0]
            rest = SBlock(tuple(s for s in body.items
                                if not (isinstance(s, SExpr) and self._step(s.expr, slot) is not None)))
            if self._writes_slot(rest, slot):
                return None
        op = cond.op
        if k == 0:
            return None
        if k > 0 and op in ("<", "<=", "!="):
            hi = lim[1] + (1 if op == "<=" else 0)
            if op == "!=" and lim[0] < start:
                return None
            if op == "!=" and k != 1:
                return None
            return max(0, -(-(hi - start) // k))
        if k < 0 and op in (">", ">=", "!="):
            lo = lim[0] - (1 if op == ">=" else 0)
            if op == "!=" and lim[1] > start:
                return None
            if op == "!=" and k != -1:
                return None
            return max(0, -(-(start - lo) // (-k)))
        return None


# --------------------------------------------------------------------------------------------
# templates


class _TemplateBuilder:
    def __init__(self, imp: _Importer, node: XNode):
        self.imp = imp
        self.node = node
        n = node.find("name")
        if n is None or not n.text.strip():
            imp.fail("template without a <name>", node.line, "XML")
        self.name = n.text.strip()
        self.where = f"template {self.name}"
        self.scope = Scope(imp.glob, self.name)

    def fail(self, msg: str, line: int | None, where: str | None = None) -> Any:
        self.imp.fail(msg, line, where or self.where)

    def build(self) -> Template:
        imp = self.imp
        saved = imp.where
        imp.where = self.where
        try:
            return self._build()
        finally:
            imp.where = saved

    def _build(self) -> Template:
        imp, node = self.imp, self.node
        args: list[TemplateArg] = []
        pnode = node.find("parameter")
        if pnode is not None and pnode.text.strip():
            try:
                params = C.parse_parameters(pnode.text, pnode.text_line or pnode.line,
                                            self.scope.typedefs())
            except C.CSyntaxError as exc:
                imp.syntax(exc)
            for p in params:
                ti = imp.type_info(p.type, self.scope)
                if p.ref:
                    self.fail(f"reference parameter '{ti.kind} &{p.name}' is not supported by "
                              "tafsm (instantiate the template by hand, or pass a constant)",
                              p.line)
                if ti.kind not in ("int", "bool") or p.dims:
                    self.fail(f"parameter '{p.name}' of type {ti.kind}{'[]' if p.dims else ''} is "
                              "not supported (only integer parameters)", p.line)
                a = TemplateArg(p.name, ti.lo, ti.hi)
                args.append(a)
                self.scope.add(p.name, Sym("arg", a, p.line), imp._adder(p.line))
        sink = _Sink()
        dnode = node.find("declaration")
        if dnode is not None and dnode.text.strip():
            imp.declarations(dnode.text, dnode.text_line or dnode.line, self.scope, sink)
        ints = imp.flush_ints(sink, self.scope, [])
        for m in sink.markers:
            if "param" in m or "input" in m:
                self.fail(f"{MARKER} marker {m!r} inside a template", m["_line"])
        # locations
        locs: list[Location] = []
        ids: dict[str, str] = {}
        names_seen: set[str] = set()
        for k, ln in enumerate(node.findall("location")):
            lid = ln.attrs.get("id")
            if not lid:
                self.fail("location without an id", ln.line)
            if lid in ids:
                self.fail(f"duplicate location id '{lid}'", ln.line)
            nn = ln.find("name")
            name = nn.text.strip() if nn is not None and nn.text.strip() else None
            if name is None:
                name = lid if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", lid) else f"loc{k}"
                while name in names_seen:
                    name += "_"
            names_seen.add(name)
            ids[lid] = name
            lw = f"{self.where}, location {name}"
            inv: tuple[ClockConstraint, ...] = ()
            safe = False
            doc = ""
            for lab in ln.findall("label"):
                kind = lab.attrs.get("kind", "")
                line = lab.text_line or lab.line
                if kind == "invariant":
                    if lab.text.strip():
                        inv = self.invariant(lab.text, line, lw)
                elif kind == "comments":
                    meta, doc = _comment_meta(lab.text)
                    safe = bool(meta.get("safe", False))
                elif kind == "exponentialrate":
                    self.fail("exponential rates (statistical model checking) are not supported",
                              line, lw)
                else:
                    self.fail(f"location label kind '{kind}' is not supported", line, lw)
            for c in ln.children:
                if c.tag not in ("name", "label", "urgent", "committed"):
                    self.fail(f"unknown element <{c.tag}> in a location", c.line, lw)
            urgent = ln.find("urgent") is not None
            committed = ln.find("committed") is not None
            locs.append(Location(name, inv, urgent, committed, safe, doc, imp.origin(ln.line)))
        if node.findall("branchpoint"):
            self.fail("branchpoints (probabilistic edges) are not supported",
                      node.findall("branchpoint")[0].line)
        init = node.find("init")
        if init is None or init.attrs.get("ref") not in ids:
            if not locs:
                self.fail("template has no locations", node.line)
            self.fail("no (valid) <init ref=...> initial location", (init or node).line)
        initial = ids[init.attrs["ref"]]
        edges: list[Edge] = []
        for k, tn in enumerate(node.findall("transition")):
            edges.extend(self.transition(k, tn, ids))
        for c in node.children:
            if c.tag not in ("name", "parameter", "declaration", "location", "init", "transition",
                             "branchpoint"):
                self.fail(f"unknown element <{c.tag}> in a template", c.line)
        consts = tuple(sink.consts)
        return Template(self.name, tuple(locs), tuple(edges), initial, tuple(args),
                        tuple(sink.clocks), tuple(ints), consts, tuple(sink.functions),
                        _doc_of(sink.comments), imp.origin(node.line))

    def conv(self, bound: dict[str, int] | None = None) -> _Conv:
        return _Conv(self.imp, self.scope, bound or {})

    def parse(self, text: str, line: int) -> Any:
        try:
            return C.parse_expression(text, line, self.scope.typedefs())
        except C.CSyntaxError as exc:
            self.imp.syntax(exc)

    def invariant(self, text: str, line: int, where: str) -> tuple[ClockConstraint, ...]:
        e = self.parse(text, line)
        self.imp.where = where
        try:
            conv = self.conv()
            conv.check_prime(e)
            g = conv.bool(e)
            try:
                cc, data = split_guard(g, where)
            except ModelError as exc:
                self.fail(exc.message, line, where)
            if data is not TRUE and data.key() != TRUE.key():
                self.fail(f"invariant has a data condition '{data}' (not supported: invariants "
                          "must be clock upper bounds)", line, where)
            return cc
        finally:
            self.imp.where = self.where

    def transition(self, k: int, tn: XNode, ids: dict[str, str]) -> list[Edge]:
        imp = self.imp
        s, t = tn.find("source"), tn.find("target")
        if s is None or t is None or s.attrs.get("ref") not in ids or t.attrs.get("ref") not in ids:
            self.fail(f"transition #{k} has no valid source/target", tn.line)
        src, tgt = ids[s.attrs["ref"]], ids[t.attrs["ref"]]
        where = f"{self.where}, transition #{k} ({src} -> {tgt})"
        labels: dict[str, tuple[str, int]] = {}
        for lab in tn.findall("label"):
            kind = lab.attrs.get("kind", "")
            line = lab.text_line or lab.line
            if kind not in ("select", "guard", "synchronisation", "assignment", "comments"):
                what = {"probability": "probabilistic weights (statistical model checking)"}.get(
                    kind, f"label kind '{kind}'")
                self.fail(f"{what} is not supported", line, where)
            if kind in labels:
                self.fail(f"two '{kind}' labels on one transition", line, where)
            labels[kind] = (lab.text, line)
        for c in tn.children:
            if c.tag not in ("source", "target", "label", "nail"):
                self.fail(f"unknown element <{c.tag}> in a transition", c.line, where)
        meta, doc = _comment_meta(labels["comments"][0]) if "comments" in labels else ({}, "")
        name = meta.get("name")
        prio = meta.get("priority")
        sel: list[tuple[str, range]] = []
        if "select" in labels and labels["select"][0].strip():
            text, line = labels["select"]
            try:
                items = C.parse_select(text, line, self.scope.typedefs())
            except C.CSyntaxError as exc:
                imp.syntax(exc, where)
            for v, ty, ln in items:
                ti = imp.type_info(ty, self.scope)
                if ti.kind not in ("int", "bool") or not ti.bounded:
                    self.fail(f"select {v} : {C.print_type(ty)} is not over a bounded range", ln,
                              where)
                sel.append((v, range(ti.lo, ti.hi + 1)))
        n_comb = 1
        for _, r in sel:
            n_comb *= len(r)
        if n_comb > MAX_SELECT:
            self.fail(f"select expands into {n_comb} edges (at most {MAX_SELECT})",
                      labels["select"][1], where)
        trees = {}
        for kind in ("guard", "synchronisation", "assignment"):
            if kind in labels and labels[kind][0].strip():
                text, line = labels[kind]
                try:
                    if kind == "guard":
                        trees[kind] = (C.parse_expression(text, line, self.scope.typedefs()), line)
                    elif kind == "synchronisation":
                        trees[kind] = (C.parse_sync(text, line, self.scope.typedefs()), line)
                    else:
                        trees[kind] = (C.parse_expression_list(text, line, self.scope.typedefs()),
                                       line)
                except C.CSyntaxError as exc:
                    imp.syntax(exc, where)
        out: list[Edge] = []
        combos = list(product(*[r for _, r in sel])) if sel else [()]
        for ci, vals in enumerate(combos):
            bound = {v: x for (v, _), x in zip(sel, vals)}
            conv = self.conv(bound)
            imp.where = where
            cg: tuple[ClockConstraint, ...] = ()
            dg: BoolExpr = TRUE
            if "guard" in trees:
                g_tree, gline = trees["guard"]
                conv.check_prime(g_tree)
                g = conv.bool(g_tree)
                if _impure(g):
                    self.fail("the guard calls a function that changes variables (guards must be "
                              "side-effect free)", gline, where)
                try:
                    cg, dg = split_guard(g, where)
                except ModelError as exc:
                    self.fail(exc.message, gline, where)
            sync = None
            if "synchronisation" in trees:
                (ce, d, sline), _ = trees["synchronisation"]
                sync = self.sync(conv, ce, d, sline, where)
            ups: list[Any] = []
            if "assignment" in trees:
                lst, _ = trees["assignment"]
                for u in lst:
                    ups.append(conv.update(u))
            ename = name
            if name is not None and len(combos) > 1:
                ename = f"{name}_{ci}"
            out.append(Edge(src, tgt, cg, dg, sync, tuple(ups), prio, ename, doc,
                            imp.origin(tn.line)))
        imp.where = self.where
        return out

    def sync(self, conv: _Conv, ce: Any, d: str, line: int, where: str) -> Sync:
        idx = None
        base = ce
        if isinstance(ce, C.IndexE):
            base = ce.base
            if not isinstance(base, C.Name):
                self.fail("multi-dimensional channel arrays are not supported", line, where)
            idx = conv.int(ce.index)
            if _impure(idx):
                self.fail("the channel index calls a function that changes variables", line, where)
        if not isinstance(base, C.Name):
            self.fail(f"'{self.imp._text(ce)}' is not a channel", line, where)
        s = self.scope.get(base.id)
        if s is None or s.kind != "chan":
            self.fail(f"'{base.id}' is not a channel" if s else f"undeclared channel '{base.id}'",
                      line, where)
        return Sync(base.id, d, idx)


def _comment_meta(text: str) -> tuple[dict[str, Any], str]:
    meta: dict[str, Any] = {}
    doc_lines = []
    for ln in text.splitlines():
        m = _MARKER_RE.search(ln)
        if m:
            try:
                d = json.loads(m.group(1))
            except ValueError:
                d = None
            if isinstance(d, dict):
                meta.update(d)
                continue
        if ln.strip().startswith("tafsm:"):
            continue
        doc_lines.append(ln)
    return meta, "\n".join(doc_lines).strip()


# --------------------------------------------------------------------------------------------
# entry points


def loads_uppaal(text: str | bytes, filename: str = "<string>") -> Network:
    """Import an UPPAAL XML document given as text (see the module docstring)."""
    root = parse_xml(text, filename)
    return _Importer(root, filename).run()


def load_uppaal(path: str | os.PathLike[str]) -> Network:
    """Import an UPPAAL XML file.

    Raises :class:`tafsm.errors.ModelError` (with file and line) for malformed XML, refused
    XML constructs (DOCTYPE internal subsets, entities) and every unsupported UPPAAL
    construct; :class:`tafsm.errors.ValidationError` if the imported network is not valid.
    """
    p = os.fspath(path)
    try:
        with open(p, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise ModelError(f"cannot read {p}: {exc.strerror}", p) from None
    return loads_uppaal(data, p)
