"""Fuzzing the two parsers users feed text to: "a clear error or success, never another
exception".

Queries are built from a soup of the query language's tokens and stray characters; UPPAAL
files are a valid small model with random edits (insertions, deletions, replacements).  The
``ci`` profile of ``tests/conftest.py`` runs a few dozen examples; ``HYPOTHESIS_PROFILE=
thorough`` runs thousands.  Inputs are kept shallow: deep nesting is covered (as known
failures) in ``test_hardening_importer_xfail.py``.
"""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from tafsm.errors import ModelError, TafsmError
from tafsm.missions import get_model

VTXO = get_model("vtxo")

TOKENS = ["E<>", "A[]", "E[]", "A<>", "-->", "within", "deadlock", "sup", "inf", "{", "}", ":",
          "Mission", ".", "End", "Science", "obj", "t0", "t2", "u2", "DUR", "[", "]", "(", ")",
          "&&", "||", "!", "not", "and", "or", "imply", "==", "!=", "<", "<=", ">", ">=", "+",
          "-", "*", "/", "%", "0", "1", "8", "72", "-1", "99999999999999999999", "forall",
          "exists", "sum", "i", "int", ",", "?", "'", '"', "\\", "\x00", "é", " ", "\t"]


@given(st.lists(st.sampled_from(TOKENS), max_size=14).map(" ".join) | st.text(max_size=30))
def test_the_query_parser_answers_or_refuses_clearly(text):
    from verification.queries import parse_query

    try:
        q = parse_query(text, VTXO)
    except ModelError as exc:
        assert str(exc)  # a message, naming the position
        return
    assert str(q)  # what parsed prints


SMALL = (
    '<?xml version="1.0" encoding="utf-8"?>\n<nta><declaration>clock x; int[0,3] n = 0;'
    " const int K = 2;</declaration><template><name>P</name>"
    '<location id="a"><name>A</name><label kind="invariant">x &lt;= K</label></location>'
    '<location id="b"><name>B</name></location><init ref="a"/>'
    '<transition><source ref="a"/><target ref="b"/><label kind="guard">x &gt;= 1</label>'
    '<label kind="assignment">x = 0, n = n + 1</label></transition></template>'
    "<system>system P;</system><queries><query><formula>E&lt;&gt; P.B</formula>"
    "</query></queries></nta>"
)

PIECES = ["<", ">", "/", "&", "&lt;", ";", "=", '"', "'", " ", "x", "n", "0", "-1", "[", "]",
          "(", ")", "{", "}", "!", "<location>", "</template>", "<![CDATA[", "]]>", "\x00",
          "int", "clock", "chan", "urgent", "->", "@tafsm {}", "//", "/*", "é"]


@st.composite
def edited_models(draw):
    text = SMALL
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 6)))
        text = text[:i] + draw(st.sampled_from(PIECES + [""])) + text[j:]
    return text


@given(edited_models())
def test_the_uppaal_importer_answers_or_refuses_clearly(tmp_path_factory, text):
    from tafsm.io.uppaal import load_uppaal

    f = tmp_path_factory.mktemp("fuzz") / "m.xml"
    f.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        net = load_uppaal(str(f))
    except TafsmError as exc:
        assert str(exc)
        return
    assert net.sha256()


# ---- evidence files: replay, trace and certificate re-checks --------------------------------

JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-10 ** 30, 10 ** 30) | st.floats()
    | st.sampled_from(["3/2", "1e999999999", "nan", "-1", "Mission.k04", "Mission", "End",
                       "1/" + "9" * 200_000, "A[] not deadlock", "E<> Mission.End("]),
    lambda kids: st.lists(kids, max_size=4)
    | st.dictionaries(st.sampled_from(["delay", "edges", "clocks", "locations", "vars", "kind",
                                       "time", "seq", "params", "Mission.t0", "Mission"]),
                      kids, max_size=5),
    max_leaves=12)


@given(JSON, JSON)
def test_forged_evidence_is_refused_never_raised(steps, cert):
    from verification.certificates import recheck, recheck_trace

    res = recheck_trace(VTXO, None, steps if isinstance(steps, list) else [steps],
                        "E<> Mission.End")
    assert not res.ok and res.reason
    if isinstance(cert, dict):
        cert = dict(cert, format="tafsm-smt-certificate/1", model_sha256=VTXO.sha256(),
                    semantics="discrete-then-delay")
    assert not recheck(VTXO, cert).ok
