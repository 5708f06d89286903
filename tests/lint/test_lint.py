"""Each lint fires on a model built to have exactly that defect, and not on its repair."""

import pytest

from tafsm import And
from tafsm.lint import lint
from tafsm.missions import get_model


def codes(net, code=None):
    fs = lint(net, waivers={})
    return [f for f in fs if code is None or f.code == code]


def test_vtxo_is_clean_and_paper_is_not():
    assert [f for f in lint(get_model("vtxo")) if f.severity != "info" and not f.waiver] == []
    found = {f.code for f in lint(get_model("vtxo-paper"))}
    assert {"TA001", "TA002", "TA004"} <= found


def test_paper_findings_name_the_printed_elements():
    fs = lint(get_model("vtxo-paper"))
    ta001 = {f.element for f in fs if f.code == "TA001"}
    assert ta001 == {"VTXO.Stabilization", "VTXO.Transient", "VTXO.Science",
                     "VTXO.NextObject", "VTXO.Decommissioning"}
    assert all(f.file and f.file.endswith("vtxo_paper.py") and f.line for f in fs)


def test_unreset_clock(make_one_process):
    def build(net, t):
        x = t.clock("x")
        t.location("A", initial=True)
        t.location("B", invariant=x <= 5)
        t.edge("A", "B")                       # x not reset on entry
        t.edge("B", "A", guard=x >= 5)
    assert [f.element for f in codes(make_one_process(build), "TA001")] == ["T.B"]

    def fixed(net, t):
        x = t.clock("x")
        t.location("A", initial=True)
        t.location("B", invariant=x <= 5)
        t.edge("A", "B", reset=[x])
        t.edge("B", "A", guard=x >= 5)
    assert codes(make_one_process(fixed), "TA001") == []


def test_no_progress(make_one_process):
    def build(net, t):
        x = t.clock("x")
        t.location("A", initial=True)
        t.location("B")
        t.edge("A", "B", guard=x >= 3, reset=[x])
    assert [f.element for f in codes(make_one_process(build), "TA002")] == ["T.A"]


def test_zeno_cycle(make_one_process):
    def build(net, t):
        x = t.clock("x")
        t.location("A", initial=True)
        t.location("B")
        t.edge("A", "B", reset=[x])
        t.edge("B", "A", guard=x >= 0)
    assert len(codes(make_one_process(build), "TA003")) == 1

    def fixed(net, t):
        x = t.clock("x")
        t.location("A", initial=True, invariant=x <= 2)
        t.location("B", invariant=x <= 2)
        t.edge("A", "B", guard=x >= 1, reset=[x])
        t.edge("B", "A", guard=x >= 1, reset=[x])
    assert codes(make_one_process(fixed), "TA003") == []


def test_zeno_parameter_lower_bound_counts_its_minimum(make_one_process):
    def build(net, t):
        u = net.parameter("u", 0, 5)
        x = t.clock("x")
        t.location("A", initial=True)
        t.edge("A", "A", guard=x >= u, reset=[x])   # u may be 0: Zeno
    assert len(codes(make_one_process(build), "TA003")) == 1


def test_overlapping_guards_and_priorities(make_one_process):
    def build(net, t, prio=None):
        x = t.clock("x")
        n = t.int("n", 0, 3)
        t.location("A", initial=True, invariant=x <= 10)
        t.location("B")
        t.location("C")
        t.edge("A", "B", guard=And(x >= 2, n < 2))
        t.edge("A", "C", guard=And(x >= 5, n >= 1), priority=prio)
    assert len(codes(make_one_process(build), "TA004")) == 1
    assert codes(make_one_process(lambda net, t: build(net, t, prio=1)), "TA004") == []

    def disjoint(net, t):
        x = t.clock("x")
        t.location("A", initial=True, invariant=x <= 10)
        t.location("B")
        t.edge("A", "B", guard=x < 5)
        t.edge("A", "B", guard=x >= 5)
    assert codes(make_one_process(disjoint), "TA004") == []


def test_unreachable_location_and_dead_edges(make_one_process):
    def build(net, t):
        x = t.clock("x")
        net.channel("c")
        t.location("A", initial=True, invariant=x <= 3)
        t.location("B")
        t.location("Lost")
        t.location("Safe", safe=True)
        t.edge("A", "B", guard=x > 4)                   # unsatisfiable with the invariant
        t.edge("A", "B", guard=x <= 3)
        t.edge("Lost", "A")                             # source unreachable
    fs = codes(make_one_process(build))
    assert [f.element for f in fs if f.code == "TA005"] == ["T.Lost"]
    dead = sorted(f.element for f in fs if f.code == "TA006")
    assert dead == ["T.e0 (A -> B)", "T.e2 (Lost -> A)"]


def test_binary_sync_without_partner_is_dead(make_one_process):
    def build(net, t):
        c = net.channel("c")
        t.location("A", initial=True)
        t.edge("A", "A", sync=c.send())
    fs = codes(make_one_process(build), "TA006")
    assert len(fs) == 1 and "no edge answers" in fs[0].message


def test_timelock(make_one_process):
    def build(net, t):
        x = t.clock("x")
        t.location("A", initial=True, invariant=x <= 5)
        t.location("B")
        t.edge("A", "B", guard=x > 5)        # the paper's strict guard against an invariant
    assert [f.element for f in codes(make_one_process(build), "TA007")] == ["T.A"]


def test_unused_declarations(make_one_process):
    def build(net, t):
        net.const("K", 3)
        net.int("spare", 0, 1)
        t.clock("y")
        t.location("A", initial=True)
    found = sorted(f.element for f in codes(make_one_process(build), "TA008"))
    assert found == ["K", "T.y", "spare"]


def test_waivers_are_attached_not_dropped(make_one_process):
    def build(net, t):
        t.location("A", initial=True)
        t.location("Lost")
    net = make_one_process(build)
    fs = lint(net, waivers={("TA005", "T.Lost"): "kept for the ground segment"})
    (f,) = [f for f in fs if f.code == "TA005"]
    assert f.waiver == "kept for the ground segment"


@pytest.mark.parametrize("name", ["vtxo", "vtxo-paper"])
def test_findings_are_deterministic(name):
    assert lint(get_model(name)) == lint(get_model(name))
