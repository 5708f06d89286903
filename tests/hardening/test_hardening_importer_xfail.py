"""Issue 15, the parts in the UPPAAL importer, the C-like functions and the query parser.

These began as ``xfail(strict=True)`` regression tests written while the files were being
refactored; each case that ended in a traceback, a hang or a silent acceptance is fixed now,
and the markers are gone.  The module keeps its name so the history stays easy to follow.

The contract every case checks: a clear project error (:class:`tafsm.errors.ModelError` naming
the file / line / element), quickly -- never another exception, never a hang.
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
import textwrap

import pytest

from tafsm.errors import ModelError

UPPAAL_DOCTYPE = ("<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' "
                  "'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>\n")


def model_xml(decl="", guard="x &gt;= 1", inv="x &lt;= 5", doctype="", enc="utf-8",
              init="l0", src="l0", update="x = 0", fn="", marker=""):
    """A one-template UPPAAL model with the given pieces."""
    return (f'<?xml version="1.0" encoding="{enc}"?>\n{doctype}<nta>{marker}<declaration>'
            f"clock x; clock y; int[0,10] n = 0; {decl}{fn}</declaration>"
            '<template><name>P</name><location id="l0"><name>A</name>'
            f'<label kind="invariant">{inv}</label></location>'
            f'<location id="l1"><name>B</name></location><init ref="{init}"/>'
            f'<transition><source ref="{src}"/><target ref="l1"/>'
            f'<label kind="guard">{guard}</label><label kind="assignment">{update}</label>'
            "</transition></template><system>system P;</system></nta>")


def load(tmp_path, text, name="m.xml"):
    from tafsm.io.uppaal import load_uppaal

    f = tmp_path / name
    f.write_text(text, encoding="utf-8")
    return load_uppaal(str(f))


def refused(tmp_path, text, *words):
    """The import fails with a ModelError whose message contains ``words``."""
    with no_deep_traceback(), pytest.raises(ModelError) as info:
        load(tmp_path, text)
    for w in words:
        assert w in str(info.value)


@contextlib.contextmanager
def no_deep_traceback():
    """Turn a RecursionError into a short failure (pytest spends seconds formatting the
    thousand frames of the real one)."""
    try:
        yield
    except RecursionError:
        raise AssertionError("RecursionError") from None


def test_the_helper_model_loads(tmp_path):  # the baseline the xfail cases vary
    net = load(tmp_path, model_xml())
    assert [p.name for p in net.processes] == ["P"]


def test_undefined_entity_without_doctype_is_refused(tmp_path):  # handled already
    refused(tmp_path, model_xml(inv="x &lt;= 1&zero;"), "entity")


# ---- item 5: undefined entities are never dropped ------------------------------------------


def test_undefined_entity_with_the_uppaal_doctype_is_refused(tmp_path):
    refused(tmp_path, model_xml(inv="x &lt;= 1&zero;", doctype=UPPAAL_DOCTYPE), "zero")


# ---- importer tracebacks -------------------------------------------------------------------


def test_unknown_xml_encoding_is_a_model_error(tmp_path):
    refused(tmp_path, model_xml(enc="klingon-8"), "klingon-8")


def test_clock_disequality_guard_is_a_model_error(tmp_path):
    refused(tmp_path, model_xml(guard="x != y"), "!=")


def test_a_5000_digit_literal_is_a_model_error(tmp_path):
    refused(tmp_path, model_xml(decl="int[0,10] m = " + "9" * 5000 + ";"), "digits")


def test_dangling_init_ref_names_the_id(tmp_path):
    refused(tmp_path, model_xml(init="nope"), "nope")


def test_dangling_source_ref_names_the_id(tmp_path):
    refused(tmp_path, model_xml(src="ghost"), "ghost")


def _vtxo_xml() -> str:
    from tafsm.export import to_uppaal_xml
    from tafsm.missions import get_model

    return to_uppaal_xml(get_model("vtxo"))


@pytest.mark.parametrize("old,new", [
    ('"lo": 8,', '"lo": "eight",'),
    ('"hi": 72,', '"hi": [72],'),
    ('{"network": "vtxo", "time_unit": "s"}', '{"network": 5, "time_unit": 7}'),
    ('"param": "u2"', '"param": ["u2"]'),
])
def test_markers_with_wrong_value_types(tmp_path, old, new):
    src = _vtxo_xml()
    assert old in src
    refused(tmp_path, src.replace(old, new), "@tafsm")


def test_marker_input_must_be_a_channel_name(tmp_path):
    refused(tmp_path, _vtxo_xml().replace('"input": "accuracy_lost"', '"input": 3'), "@tafsm")


# ---- deep nesting: iterative parsing or a bounded depth with a clear message -------------


@pytest.mark.parametrize("case", ["parens", "nots", "sum", "ternary", "blocks"])
def test_deep_nesting_in_declarations_and_labels(tmp_path, case):
    n = 20_000  # far beyond Python's recursion limit (1000)
    text = {
        "parens": lambda: model_xml(guard="(" * n + "x &gt;= 1" + ")" * n),
        "nots": lambda: model_xml(update="n = " + "!" * n + "0"),
        "sum": lambda: model_xml(update="n = " + "+".join(["0"] * n)),
        "ternary": lambda: model_xml(update="n = " + "1 ? " * n + "0" + " : 0" * n),
        "blocks": lambda: model_xml(fn="void f() { " + "{" * n + "}" * n + " }"),
    }[case]()
    refused(tmp_path, text)


def test_deep_json_in_a_marker(tmp_path):
    src = _vtxo_xml().replace('{"network": "vtxo", "time_unit": "s"}',
                              '{"network": "vtxo", "time_unit": "s", "x": '
                              + "[" * 20_000 + "]" * 20_000 + "}")
    refused(tmp_path, src, "@tafsm")


# ---- queries (item 4, parser side) ---------------------------------------------------------


def _vtxo():
    from tafsm.missions import get_model

    return get_model("vtxo")


@pytest.mark.parametrize("q", ["%%% ###", "", "   ", "E<> Foo.Bar", "E<> Mission.obj ** 2",
                               "E<> Mission.obj == 1 / 0", "E<> DUR[99] == 1",
                               "E<> Mission.End E<> Mission.End", "E<> Mission.End\x00"])
def test_malformed_queries_are_model_errors(q):  # handled already: keep them so
    from verification.queries import parse_query

    with pytest.raises(ModelError):
        parse_query(q, _vtxo())


@pytest.mark.parametrize("q", ["E<> Mission.obj / 0 == 1", "E<> Mission.obj % 0 == 1"])
def test_division_by_constant_zero_in_a_query(q):
    from verification.queries import parse_query

    with pytest.raises(ModelError, match="zero"):
        parse_query(q, _vtxo())


@pytest.mark.parametrize("q", ["E<> " + "(" * 20_000 + "Mission.End" + ")" * 20_000,
                               "E<> " + "!" * 20_000 + "Mission.End"], ids=["parens", "nots"])
def test_deep_nesting_in_queries(q):
    from verification.queries import parse_query

    with no_deep_traceback(), pytest.raises(ModelError):
        parse_query(q, _vtxo())


def test_deep_nesting_in_a_query_file(tmp_path):
    from verification.queries import load_query_file, parse_query

    f = tmp_path / "deep.q"
    f.write_text("E<> " + "(" * 20_000 + "Mission.End" + ")" * 20_000 + "\n")
    with no_deep_traceback(), pytest.raises(ModelError):
        for q in load_query_file(str(f)):
            parse_query(q.formula, _vtxo())


# ---- hangs and memory: in a subprocess with a time and memory cap -------------------------


def _bounded(code: str, seconds: float, mem_mib: int = 1024) -> subprocess.CompletedProcess:
    """Run ``code``; it must print REFUSED (a ModelError) within ``seconds`` and ``mem_mib``."""
    def cap() -> None:  # pragma: no cover - runs in the child
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (mem_mib * 2 ** 20, mem_mib * 2 ** 20))

    prog = textwrap.dedent("""
        import sys
        from tafsm.errors import ModelError
        try:
        {body}
        except ModelError as exc:
            print("REFUSED", exc)
    """).format(body=textwrap.indent(textwrap.dedent(code), "    "))
    try:
        return subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True,
                              timeout=seconds, preexec_fn=cap, check=False)
    except subprocess.TimeoutExpired:
        pytest.fail(f"no answer within {seconds} s")


def test_forall_over_a_huge_range_is_refused_up_front():
    p = _bounded("""
        from tafsm.missions import get_model
        from verification.queries import parse_query
        parse_query("A[] forall (i : int[0, 1000000000]) i >= 0", get_model("vtxo"))
    """, 4)
    assert "REFUSED" in p.stdout, p.stderr[-300:]


def test_a_huge_constant_is_refused_up_front(tmp_path):
    f = tmp_path / "k.xml"
    f.write_text(model_xml(decl="const int K = 1 &lt;&lt; 100000000000;"))
    p = _bounded(f"""
        from tafsm.io.uppaal import load_uppaal
        load_uppaal({str(f)!r})
    """, 10, mem_mib=400)
    assert "REFUSED" in p.stdout, p.stderr[-300:]


def test_a_huge_array_is_refused_up_front(tmp_path):
    f = tmp_path / "a.xml"
    f.write_text(model_xml(decl="int a[100000000];"))
    p = _bounded(f"""
        from tafsm.io.uppaal import load_uppaal
        from tafsm.semantics import System
        System(load_uppaal({str(f)!r}))
    """, 10, mem_mib=400)
    assert "REFUSED" in p.stdout, p.stderr[-300:]


def test_a_range_loop_in_a_function_respects_the_budget(tmp_path):
    f = tmp_path / "loop.xml"
    f.write_text(model_xml(fn="int f() { int s = 0; for (i : int[0,1000000000]) "
                              "{ s = (s + 1) % 10; } return s; }", update="n = f()"))
    try:
        p = subprocess.run([sys.executable, "-m", "tafsm", "check", str(f), "--time-limit", "1",
                            "--query", "E<> P.B"], capture_output=True, text=True, timeout=6,
                           check=False)
    except subprocess.TimeoutExpired:
        pytest.fail("still running after 6 s with --time-limit 1")
    assert p.returncode in (1, 2) and "Traceback" not in p.stderr


# ---- limits refuse what is too large, and accept what is just inside ---------------------


def _chain(n: int) -> str:
    """``n`` functions, each calling the previous one."""
    return "int f0() { return 0; } " + " ".join(
        f"int f{i}() {{ return f{i - 1}() + 1; }}" for i in range(1, n))


def _n_after_the_edge(system):
    """The value of ``n`` after the helper model's one edge (its update runs the function)."""
    (joint,) = system.transitions(system.initial())
    assert joint.error is None, joint.error
    _, vals = joint.target
    return dict(zip(system.var_names, vals))["n"]


def test_a_long_call_chain_is_refused_with_the_function_named(tmp_path):
    from tafsm.io.uppaal.fbuilder import MAX_CALL_DEPTH

    n = MAX_CALL_DEPTH + 1
    refused(tmp_path, model_xml(fn=_chain(n), update=f"n = f{n - 1}() % 10"), f"f{n - 1}",
            "nested calls")


def test_a_call_chain_at_the_limit_evaluates(tmp_path):
    from tafsm.io.uppaal.fbuilder import MAX_CALL_DEPTH
    from tafsm.semantics import System

    n = MAX_CALL_DEPTH
    net = load(tmp_path, model_xml(fn=_chain(n), update=f"n = f{n - 1}() % 10"))
    assert _n_after_the_edge(System(net)) == (n - 1) % 10


def test_a_range_loop_that_returns_within_the_cap_runs(tmp_path):
    from tafsm.semantics import System

    net = load(tmp_path, model_xml(fn="int f() { for (i : int[0,1000000000]) { if (i == 7) "
                                       "return i; } return 0; }", update="n = f()"))
    assert _n_after_the_edge(System(net)) == 7


def test_limits_accept_what_is_just_inside(tmp_path):
    from tafsm.io.uppaal.importer import MAX_ARRAY_SIZE

    net = load(tmp_path, model_xml(decl="const int K = 1 &lt;&lt; 62; int[0,1] a[4]; "
                                        f"const int M = {'9' * 100};"))
    assert {c.name: c.value for c in net.consts}["K"] == 1 << 62
    refused(tmp_path, model_xml(decl=f"int a[{MAX_ARRAY_SIZE + 1}];"), str(MAX_ARRAY_SIZE))
    refused(tmp_path, model_xml(decl="const int M = " + "9" * 101 + ";"), "101 digits")


def test_moderate_nesting_is_still_read(tmp_path):
    """The depth bound refuses attacks, not real models: 150 parentheses (about 3,000 parser
    frames, beyond Python's default recursion limit) and a 150-term sum are read."""
    from verification.queries import parse_query

    n = 150
    net = load(tmp_path, model_xml(guard="(" * n + "x &gt;= 1" + ")" * n,
                                   update="n = (" + "+".join(["n"] * n) + ") % 10"))
    assert net.templates[0].edges[0].label().startswith("A -> B {x >= 1;")
    assert str(parse_query("E<> " + "(" * n + "P.B" + ")" * n, net)) == "E<> P.B"


@pytest.mark.parametrize("case", ["missing", "directory", "not-utf8", "nul"])
def test_unreadable_query_files_are_model_errors(tmp_path, case):
    from verification.queries import load_query_file

    f = tmp_path / "q.q"
    if case == "directory":
        f.mkdir()
    elif case == "not-utf8":
        f.write_bytes(b"E<> P.B\n\xc3\x28\n")
    elif case == "nul":
        f.write_bytes(b"E<> P.B\nE<> P.A\x00\n")
    with pytest.raises(ModelError) as info:
        load_query_file(str(f))
    assert str(f) in str(info.value)
    if case == "nul":
        assert "line 2" in str(info.value)


def test_utf16_and_bom_query_files_are_read(tmp_path):
    from verification.queries import load_query_file

    f = tmp_path / "q.q"
    f.write_text("// @id R1 expected=holds\r\nE<> P.B\r\n", encoding="utf-16")
    assert [(q.id, q.formula, q.expected) for q in load_query_file(str(f))] == [
        ("R1", "E<> P.B", "holds")]
    f.write_bytes(b"\xef\xbb\xbfE<> P.B\n")
    assert [q.formula for q in load_query_file(str(f))] == ["E<> P.B"]


@pytest.mark.parametrize("engine", ["zones", "smt"])
def test_a_huge_shift_at_run_time_is_a_semantics_error(tmp_path, engine):
    """``k << 10^11`` with ``k`` a variable: no constant folding refuses it, and computing it
    would need gigabytes; the interpreter raises and the SMT encoding agrees (UNKNOWN)."""
    f = tmp_path / "sh.xml"
    f.write_text(model_xml(fn="int f() { int k = 1; return (k &lt;&lt; 100000000000) % 10; }",
                           update="n = f()"))
    p = _bounded(f"""
        from tafsm.io.uppaal import load_uppaal
        from verification.check import check
        r = check(load_uppaal({str(f)!r}), "E<> P.B", engine={engine!r})
        print("STATUS", r.status)
    """, 30, mem_mib=1500)
    assert "STATUS UNKNOWN" in p.stdout, (p.stdout[-300:], p.stderr[-300:])
