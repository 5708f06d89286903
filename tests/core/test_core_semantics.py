"""The shared transition relation: product, synchronisation, committed/urgent rules, updates."""

from __future__ import annotations

import itertools
import re
from fractions import Fraction as F

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tafsm import NetworkBuilder
from tafsm.errors import RangeError
from tafsm.expr import (
    And,
    BinOp,
    BoolConst,
    ClockConstraint,
    Cmp,
    Index,
    IntConst,
    Neg,
    Not,
    Or,
    Ref,
)
from tafsm.ir import Assign, Reset
from tafsm.semantics import (
    ConcreteSemantics,
    ConcreteState,
    System,
    atom_constraints,
    bound,
    delay_window,
    satisfies,
)
from tafsm.strategies import networks, parameter_valuations, timed_traces



def raises_when_taken(s, pattern):
    """The joint's update fails: ``transitions`` reports it (``error``), and the concrete
    semantics raises RangeError where the transition can be taken (here: at once)."""
    (j,) = s.transitions(s.initial())
    assert j.target is None and re.search(pattern, j.error)
    sem = ConcreteSemantics(s)
    with pytest.raises(RangeError, match=pattern):
        sem.enabled(sem.initial_states()[0])

def joints(system: System, state=None):
    return {j.ids: j for j in system.transitions(state or system.initial())}


def vars_after(system: System, j) -> dict[str, int]:
    return dict(zip(system.var_names, j.target[1]))


def locs_after(system: System, j) -> dict[str, str]:
    return {p.name: p.location_names[li] for p, li in zip(system.processes, j.target[0])}


def two_party(sender_edge, receiver_edge, *, extra=None, broadcast=False, urgent=False):
    """A network S (sender template) / R1, R2 (receiver template) on channel c."""
    net = NetworkBuilder("syncnet")
    c = net.channel("c", broadcast=broadcast, urgent=urgent)
    a = net.int("a", 0, 9)
    b = net.int("b", 0, 9)
    s = net.template("S")
    s.location("L0", initial=True)
    s.location("L1")
    sender_edge(s, c, a, b)
    r = net.template("R")
    r.location("L0", initial=True)
    r.location("L1")
    r.location("L2")
    receiver_edge(r, c, a, b)
    if extra:
        extra(net, c, a, b)
    net.process("S0", s)
    net.process("R1", r)
    net.process("R2", r)
    return System(net.build())


# ---- update order -------------------------------------------------------------------------


def test_sequential_updates_within_an_edge():
    net = NetworkBuilder("seq")
    a = net.int("a", 0, 9)
    b = net.int("b", 0, 9)
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True)
    t.edge("L0", "L0", assign=[(a, 1), (b, a)], reset=[(x, 3)])
    t.edge("L0", "L0", assign=[(a, 2), (a, a * 3), (b, a + 1)], name="chain")
    net.process("P", t)
    s = System(net.build())
    js = joints(s)
    assert vars_after(s, js[("P.e0",)]) == {"a": 1, "b": 1}  # UPPAAL: a = 1, b = a gives b = 1
    assert js[("P.e0",)].resets == ((s.clock_index["P.x"], 3),)
    assert vars_after(s, js[("P.chain",)]) == {"a": 6, "b": 7}


def test_binary_sender_updates_before_receiver():
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send(), assign=[(a, 5)]),
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.recv(), assign=[(b, a + 1)]),
    )
    js = joints(s)
    assert set(js) == {("S0.e0", "R1.e0"), ("S0.e0", "R2.e0")}
    j = js[("S0.e0", "R1.e0")]
    assert j.kind == "binary"
    assert vars_after(s, j) == {"a": 5, "b": 6}
    assert locs_after(s, j) == {"S0": "L1", "R1": "L1", "R2": "L0"}
    assert j.describe() == "S0: L0 -> L1 & R1: L0 -> L1"


def test_guards_are_evaluated_before_any_update():
    # the sender sets a = 1; the receiver's guard a == 0 is read in the source state
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send(), assign=[(a, 1)]),
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.recv(), guard=a == 0, assign=[(b, a)]),
        broadcast=True,
    )
    (j,) = joints(s).values()
    assert j.ids == ("S0.e0", "R1.e0", "R2.e0")
    assert vars_after(s, j) == {"a": 1, "b": 1}


def test_broadcast_receivers_update_in_process_order():
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send(), assign=[(a, 1)]),
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.recv(), assign=[(a, a * 2), (b, b + a)]),
        broadcast=True,
    )
    (j,) = joints(s).values()
    # S0: a = 1; R1: a = 2, b = 2; R2: a = 4, b = 6
    assert vars_after(s, j) == {"a": 4, "b": 6}
    assert j.kind == "broadcast"


# ---- binary synchronisation -------------------------------------------------------------


def test_binary_sync_needs_a_partner():
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send()),
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.recv(), guard=a > 0),
    )
    assert joints(s) == {}  # the receivers' guard is false: the sender cannot go alone
    s = two_party(
        lambda t, c, a, b: t.edge("L1", "L0", sync=c.send()),
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.recv()),
    )
    assert joints(s) == {}  # the sender is not in L1: the receivers cannot go alone


def test_binary_sync_is_not_within_one_process():
    net = NetworkBuilder("self")
    c = net.channel("c")
    t = net.template("T")
    t.location("L0", initial=True)
    t.edge("L0", "L0", sync=c.send())
    t.edge("L0", "L0", sync=c.recv())
    net.process("P", t)
    s = System(net.build())
    assert joints(s) == {}
    net.process("Q", t)
    s = System(net.build())
    assert set(joints(s)) == {("P.e0", "Q.e1"), ("Q.e0", "P.e1")}


def test_binary_sync_one_joint_per_partner_edge():
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send()),
        lambda t, c, a, b: (t.edge("L0", "L1", sync=c.recv()), t.edge("L0", "L2", sync=c.recv())),
    )
    assert set(joints(s)) == {("S0.e0", f"R{i}.e{k}") for i in (1, 2) for k in (0, 1)}


def test_channel_arrays_match_by_index():
    net = NetworkBuilder("arr")
    c = net.channel("c", size=3)
    s = net.template("S", args=[("i", 0, 2)])
    s.location("L0", initial=True)
    s.location("L1")
    s.edge("L0", "L1", sync=c[s.arg("i")].send())
    r = net.template("R")
    r.location("L0", initial=True)
    r.location("L1")
    r.edge("L0", "L1", sync=c[1].recv())
    net.system(s)
    net.process("Rx", r)
    sy = System(net.build())
    assert set(joints(sy)) == {("S1.e0", "Rx.e0")}


def test_channel_index_out_of_bounds():
    net = NetworkBuilder("arr")
    c = net.channel("c", size=2)
    n = net.int("n", 0, 5, 4)
    t = net.template("T")
    t.location("L0", initial=True)
    t.edge("L0", "L0", sync=c[n].send())
    net.process("P", t)
    with pytest.raises(RangeError, match="channel index 4 out of bounds for c\\[2\\]"):
        System(net.build()).transitions(System(net.build()).initial())


# ---- broadcast ---------------------------------------------------------------------------


def test_broadcast_sender_with_no_receiver_still_fires():
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send()),
        lambda t, c, a, b: t.edge("L1", "L2", sync=c.recv()),
        broadcast=True,
    )
    (j,) = joints(s).values()
    assert j.ids == ("S0.e0",) and j.kind == "broadcast"
    assert locs_after(s, j) == {"S0": "L1", "R1": "L0", "R2": "L0"}


def test_broadcast_every_enabled_receiver_joins():
    def receivers(t, c, a, b):
        t.edge("L0", "L1", sync=c.recv(), guard=b == 0)
    s = two_party(lambda t, c, a, b: t.edge("L0", "L1", sync=c.send()), receivers,
                  broadcast=True)
    assert set(joints(s)) == {("S0.e0", "R1.e0", "R2.e0")}  # both join: no choice to skip one


def test_broadcast_disabled_receiver_stays_behind():
    net = NetworkBuilder("bc")
    c = net.channel("c", broadcast=True)
    s = net.template("S")
    s.location("L0", initial=True)
    s.location("L1")
    s.edge("L0", "L1", sync=c.send())
    r = net.template("R", args=[("i", 1, 2)])
    r.location("L0", initial=True)
    r.location("L1")
    r.edge("L0", "L1", sync=c.recv(), guard=r.arg("i") == 2)
    net.process("S0", s)
    net.system(r)
    sy = System(net.build())
    assert set(joints(sy)) == {("S0.e0", "R2.e0")}


def test_broadcast_several_receiving_edges_give_one_joint_each():
    s = two_party(
        lambda t, c, a, b: t.edge("L0", "L1", sync=c.send()),
        lambda t, c, a, b: (t.edge("L0", "L1", sync=c.recv()), t.edge("L0", "L2", sync=c.recv())),
        broadcast=True,
    )
    assert set(joints(s)) == {("S0.e0", f"R1.e{i}", f"R2.e{k}") for i in (0, 1) for k in (0, 1)}


def test_broadcast_sender_does_not_receive_its_own_message():
    net = NetworkBuilder("own")
    c = net.channel("c", broadcast=True)
    t = net.template("T")
    t.location("L0", initial=True)
    t.location("L1")
    t.edge("L0", "L1", sync=c.send())
    t.edge("L0", "L1", sync=c.recv())
    net.process("P", t)
    net.process("Q", t)
    assert set(joints(System(net.build()))) == {("P.e0", "Q.e1"), ("Q.e0", "P.e1")}


def test_broadcast_sender_clock_guard_is_part_of_the_joint():
    net = NetworkBuilder("bcg")
    c = net.channel("c", broadcast=True)
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True)
    t.edge("L0", "L0", sync=c.send(), guard=x >= 2)
    net.process("P", t)
    s = System(net.build())
    (j,) = joints(s).values()
    xi = s.clock_index["P.x"]
    assert j.guard == ((0, xi, bound(-2, False)),)


# ---- committed and urgent ----------------------------------------------------------------


def committed_net(flag_sender: bool, flag_receiver: bool, broadcast: bool = False):
    net = NetworkBuilder("com")
    c = net.channel("c", broadcast=broadcast)
    s = net.template("ST")
    s.location("L0", initial=True, committed=flag_sender)
    s.location("L1")
    s.edge("L0", "L1", sync=c.send(), name="snd")
    s.edge("L0", "L1", name="tau")
    r = net.template("RT")
    r.location("L0", initial=True, committed=flag_receiver)
    r.location("L1")
    r.edge("L0", "L1", sync=c.recv(), name="rcv")
    r.edge("L0", "L1", name="tau")
    o = net.template("OT")
    o.location("L0", initial=True)
    o.location("L1")
    o.edge("L0", "L1", name="tau")
    net.process("S", s)
    net.process("R", r)
    net.process("O", o)
    return System(net.build())


def test_no_committed_location_everything_goes():
    s = committed_net(False, False)
    assert set(joints(s)) == {("S.snd", "R.rcv"), ("S.tau",), ("R.tau",), ("O.tau",)}
    assert s.may_delay(s.initial())


def test_committed_sender_only_its_transitions():
    s = committed_net(True, False)
    assert set(joints(s)) == {("S.snd", "R.rcv"), ("S.tau",)}
    assert not s.may_delay(s.initial())


def test_committed_receiver_allows_the_sync_with_it():
    s = committed_net(False, True)
    assert set(joints(s)) == {("S.snd", "R.rcv"), ("R.tau",)}
    s = committed_net(False, True, broadcast=True)
    assert set(joints(s)) == {("S.snd", "R.rcv"), ("R.tau",)}


def test_committed_both():
    s = committed_net(True, True)
    assert set(joints(s)) == {("S.snd", "R.rcv"), ("S.tau",), ("R.tau",)}


def test_committed_blocks_input_events_of_others():
    net = NetworkBuilder("ci")
    ev = net.channel("ev", input=True)
    a = net.template("A1")
    a.location("L0", initial=True, committed=True)
    a.location("L1")
    a.edge("L0", "L1")
    b = net.template("B")
    b.location("L0", initial=True)
    b.edge("L0", "L0", sync=ev.recv())
    net.process("P", a)
    net.process("Q", b)
    s = System(net.build())
    assert set(joints(s)) == {("P.e0",)}
    state = joints(s)[("P.e0",)].target
    (j,) = joints(s, state).values()
    assert j.ids == ("Q.e0",) and j.kind == "input"


def test_urgent_location_forbids_delay_only():
    net = NetworkBuilder("urg")
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True, urgent=True)
    t.location("L1")
    t.edge("L0", "L1", guard=x <= 0)
    net.process("P", t)
    s = System(net.build())
    sem = ConcreteSemantics(s)
    (init,) = sem.initial_states()
    assert not s.may_delay(init.discrete)
    assert sem.max_delay(init) == (F(0), False)
    assert sem.can_delay(init, F(0)) and not sem.can_delay(init, F(1, 100))
    assert [j.ids for j in sem.enabled(init)] == [("P.e0",)]


def urgent_channel_net(receiver_guard: bool):
    net = NetworkBuilder("uch")
    c = net.channel("c", urgent=True)
    n = net.int("n", 0, 1)
    s = net.template("ST")
    s.location("L0", initial=True)
    s.location("L1")
    s.edge("L0", "L1", sync=c.send())
    r = net.template("RT")
    r.location("L0", initial=True)
    r.location("L1")
    r.edge("L0", "L1", sync=c.recv(), guard=(n == 0) if receiver_guard else (n == 1))
    net.process("S", s)
    net.process("R", r)
    return System(net.build())


def test_urgent_channel_forbids_delay_while_sync_enabled():
    s = urgent_channel_net(True)
    assert not s.may_delay(s.initial())
    s = urgent_channel_net(False)  # no partner: time may pass
    assert s.may_delay(s.initial())


def test_urgent_broadcast_without_receivers_forbids_delay():
    net = NetworkBuilder("ubc")
    c = net.channel("c", broadcast=True, urgent=True)
    t = net.template("T")
    t.location("L0", initial=True)
    t.location("L1")
    t.edge("L0", "L1", sync=c.send())
    net.process("P", t)
    s = System(net.build())
    assert not s.may_delay(s.initial())
    (j,) = s.transitions(s.initial())
    assert s.may_delay(j.target)


def test_input_channels_fire_alone():
    net = NetworkBuilder("inp")
    ev = net.channel("ev", input=True)
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True)
    t.location("L1")
    t.edge("L0", "L1", sync=ev.recv(), guard=x > 1)
    net.process("P", t)
    net.process("Q", t)
    s = System(net.build())
    js = joints(s)
    assert set(js) == {("P.e0",), ("Q.e0",)}
    assert all(j.kind == "input" for j in js.values())
    assert s.may_delay(s.initial())


# ---- invariants, ranges -----------------------------------------------------------------


def test_target_invariant_must_hold_after_resets():
    net = NetworkBuilder("tinv")
    t = net.template("T")
    x = t.clock("x")
    y = t.clock("y")
    t.location("L0", initial=True)
    t.location("L1", invariant=x <= 2)
    t.edge("L0", "L1", reset=[x], name="reset_x")
    t.edge("L0", "L1", reset=[y], name="reset_y")
    t.edge("L0", "L1", reset=[(x, 3)], name="reset_x3")
    net.process("P", t)
    s = System(net.build())
    sem = ConcreteSemantics(s)
    (init,) = sem.initial_states()
    later = sem.delay(init, F(5))
    assert [j.ids for j in sem.enabled(later)] == [("P.reset_x",)]
    assert {j.ids for j in sem.enabled(sem.delay(init, F(2)))} == {("P.reset_x",),
                                                                   ("P.reset_y",)}


def test_initial_state_violating_its_invariant_has_no_initial_state(bad_initial_net):
    assert ConcreteSemantics(System(bad_initial_net)).initial_states() == []


def test_out_of_range_assignment_raises_range_error():
    net = NetworkBuilder("rng")
    n = net.int("n", 0, 3, 3)
    t = net.template("T")
    t.location("L0", initial=True)
    t.edge("L0", "L0", assign=[(n, n + 1)])
    net.process("P", t)
    s = System(net.build())
    raises_when_taken(s, "P: L0 -> L0: n = 4 is outside its range \\[0, 3\\]")


def test_array_index_out_of_bounds_raises_range_error():
    net = NetworkBuilder("arr")
    a = net.int("a", 0, 3, size=2)
    i = net.int("i", 0, 5, 2)
    tab = net.const("TAB", [1, 2])
    t = net.template("T")
    t.location("L0", initial=True)
    t.edge("L0", "L0", assign=[(a[i], 1)])
    net.process("P", t)
    s = System(net.build())
    raises_when_taken(s, "index 2 out of bounds for a\\[2\\]")
    net2 = NetworkBuilder("arr2")
    i = net2.int("i", 0, 5, 2)
    tab = net2.const("TAB", [1, 2])
    t = net2.template("T")
    t.location("L0", initial=True)
    t.edge("L0", "L0", guard=tab[i] > 0)
    net2.process("P", t)
    s = System(net2.build())
    with pytest.raises(RangeError, match="index 2 out of bounds for TAB\\[2\\]"):
        s.transitions(s.initial())


def test_negative_clock_reset_raises_range_error():
    net = NetworkBuilder("neg")
    n = net.int("n", -3, 3, -2)
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True)
    t.edge("L0", "L0", reset=[(x, n)])
    net.process("P", t)
    s = System(net.build())
    raises_when_taken(s, "clock P.x reset to -2")


def test_range_error_only_when_the_edge_can_be_taken():
    """As in UPPAAL, an update out of range is an error only when the edge is taken: here the
    invariant x <= 5 keeps the guard x >= 10 closed, so no back end raises RangeError."""
    net = NetworkBuilder("lazy")
    n = net.int("n", 0, 3, 3)
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True, invariant=x <= 5)
    t.edge("L0", "L0", guard=x >= 10, assign=[(n, n + 1)])
    net.process("P", t)
    model = net.build()
    s = System(model)
    (j,) = s.transitions(s.initial())
    assert j.error and "outside its range" in j.error
    from tafsm.runtime import Supervisor
    from verification import smt, zones

    from tafsm.errors import Timelock

    with pytest.raises(Timelock):  # the model time-locks at x = 5; no RangeError on the way
        Supervisor(model).run(until=100)
    for engine in (zones, smt):
        assert engine.check(model, "A[] n == 3").status == "PROVED"


def test_c_semantics_of_division_and_remainder_in_updates():
    net = NetworkBuilder("cdiv")
    a = net.int("a", -9, 9, -7)
    q = net.int("q", -9, 9)
    r = net.int("r", -9, 9)
    q2 = net.int("q2", -9, 9)
    r2 = net.int("r2", -9, 9)
    t = net.template("T")
    t.location("L0", initial=True)
    t.edge("L0", "L0", assign=[(q, a / 2), (r, a % 2), (q2, IntConst(7) / -2), (r2, IntConst(7) % -2)])
    net.process("P", t)
    s = System(net.build())
    (j,) = s.transitions(s.initial())
    assert vars_after(s, j) == {"a": -7, "q": -3, "r": -1, "q2": -3, "r2": 1}


def test_template_arguments_constants_and_parameters_in_bounds():
    net = NetworkBuilder("bnd")
    u = net.parameter("u", 1, 9, default=4)
    k = net.const("K", 2)
    t = net.template("T", args=[("i", 1, 2)])
    x = t.clock("x")
    t.location("L0", initial=True, invariant=x <= u * t.arg("i"))
    t.edge("L0", "L0", guard=x >= k + t.arg("i"), reset=[x])
    net.system(t)
    s = System(net.build(), {"u": 3})
    sem = ConcreteSemantics(s)
    (init,) = sem.initial_states()
    # T1: x <= 3, T2: x <= 6, so the limit is 3 (T1's x and T2's x move together)
    assert sem.max_delay(init) == (F(3), False)
    js = joints(s)
    x1, x2 = s.clock_index["T1.x"], s.clock_index["T2.x"]
    assert js[("T1.e0",)].guard == ((0, x1, bound(-3, False)),)
    assert js[("T2.e0",)].guard == ((0, x2, bound(-4, False)),)


def test_clock_and_variable_layout():
    net = NetworkBuilder("lay")
    net.clock("g")
    net.int("v", 0, 1)
    net.int("arr", 0, 1, size=2)
    t = net.template("T")
    t.clock("x")
    t.int("n", 0, 1)
    t.location("L0", initial=True)
    net.process("P", t)
    net.process("Q", t)
    s = System(net.build())
    assert s.clock_names == ["0", "g", "P.x", "Q.x"] and s.dim == 4
    assert s.var_names == ["v", "arr[0]", "arr[1]", "P.n", "Q.n"]
    assert s.describe_state(s.initial()) == {
        "locations": {"P": "L0", "Q": "L0"},
        "vars": {"v": 0, "arr[0]": 0, "arr[1]": 0, "P.n": 0, "Q.n": 0},
    }
    assert s.location_of(s.initial(), "Q") == "L0"
    with pytest.raises(KeyError):
        s.location_of(s.initial(), "Z")


# ---- constraint helpers ------------------------------------------------------------------


def test_atom_constraints_encoding():
    assert atom_constraints(1, 0, "<", 3) == [(1, 0, 6)]
    assert atom_constraints(1, 0, "<=", 3) == [(1, 0, 7)]
    assert atom_constraints(1, 0, ">", 3) == [(0, 1, -6)]
    assert atom_constraints(1, 0, ">=", 3) == [(0, 1, -5)]
    assert atom_constraints(1, 2, "==", -1) == [(1, 2, -1), (2, 1, 3)]
    with pytest.raises(ValueError):
        atom_constraints(1, 0, "!=", 3)


def test_satisfies_and_delay_window_examples():
    v = (F(0), F(1), F(3))
    assert satisfies(v, atom_constraints(1, 0, "<", 2))
    assert not satisfies(v, atom_constraints(2, 1, "<", 2))
    assert satisfies(v, atom_constraints(2, 1, "<=", 2))
    assert delay_window(v, atom_constraints(1, 0, "<=", 4)) == (F(0), False, F(3), False)
    assert delay_window(v, atom_constraints(1, 0, "==", 4)) == (F(3), False, F(3), False)
    assert delay_window(v, atom_constraints(2, 0, "<", 3)) is None
    assert delay_window(v, atom_constraints(1, 0, ">", 1)) == (F(0), True, None, False)
    assert delay_window(v, atom_constraints(2, 1, "==", 2)) == (F(0), False, None, False)
    assert delay_window(v, atom_constraints(2, 1, "==", 1)) is None
    assert delay_window(v, []) == (F(0), False, None, False)


_ops = st.sampled_from(["<", "<=", "==", ">=", ">"])
_vals = st.fractions(min_value=0, max_value=6, max_denominator=4)


@given(
    st.lists(_vals, min_size=2, max_size=2),
    st.lists(st.tuples(st.integers(1, 2), st.integers(0, 2), _ops, st.integers(-4, 6)),
             max_size=4),
    st.fractions(min_value=0, max_value=10, max_denominator=8),
)
def test_delay_window_agrees_with_satisfies(v, atoms, d):
    """``d`` lies in the window exactly when ``v + d`` satisfies the constraints."""
    v = (F(0), *v)
    cons = [c for xi, yi, op, k in atoms if xi != yi for c in atom_constraints(xi, yi, op, k)]
    moved = (F(0),) + tuple(c + d for c in v[1:])
    inside = satisfies(moved, cons)
    w = delay_window(v, cons)
    if w is None:
        assert not inside
        return
    lo, lo_s, hi, hi_s = w
    in_window = (d > lo or (d == lo and not lo_s)) and (
        hi is None or d < hi or (d == hi and not hi_s))
    assert in_window == inside


# ---- an independent reference semantics, compared on random networks ---------------------


def _c_div(a: int, b: int) -> int:
    q = abs(a) // abs(b)
    return q if (a < 0) == (b < 0) else -q


class Reference:
    """A direct interpreter of the IR (no compilation), written from UPPAAL's semantics."""

    def __init__(self, net, params):
        self.net = net
        self.params = dict(net.default_params(), **params)
        self.templates = {t.name: t for t in net.templates}

    def value(self, e, proc, env):
        t = self.templates[proc.template]
        if isinstance(e, IntConst):
            return e.value
        if isinstance(e, Ref):
            for a, v in zip(t.args, proc.args):
                if a.name == e.name:
                    return v
            if any(d.name == e.name for d in t.ints):
                return env[f"{proc.name}.{e.name}"]
            for k in (*t.consts, *self.net.consts):
                if k.name == e.name:
                    return k.value
            if e.name in self.params:
                return self.params[e.name]
            return env[e.name]
        if isinstance(e, Index):
            arr = self.value(e.base, proc, env)
            return arr[self.value(e.index, proc, env)]
        if isinstance(e, Neg):
            return -self.value(e.arg, proc, env)
        if isinstance(e, BinOp):
            a, b = self.value(e.left, proc, env), self.value(e.right, proc, env)
            if e.op == "+":
                return a + b
            if e.op == "-":
                return a - b
            if e.op == "*":
                return a * b
            if e.op == "/":
                return _c_div(a, b)
            return a - b * _c_div(a, b)
        raise AssertionError(e)

    def holds(self, e, proc, env):
        if isinstance(e, BoolConst):
            return e.value
        if isinstance(e, Cmp):
            a, b = self.value(e.left, proc, env), self.value(e.right, proc, env)
            return {"<": a < b, "<=": a <= b, "==": a == b, "!=": a != b, ">=": a >= b,
                    ">": a > b}[e.op]
        if isinstance(e, And):
            return all(self.holds(x, proc, env) for x in e.args)
        if isinstance(e, Or):
            return any(self.holds(x, proc, env) for x in e.args)
        if isinstance(e, Not):
            return not self.holds(e.arg, proc, env)
        raise AssertionError(e)

    def joints(self, locs: dict[str, str], env: dict[str, int]):
        """Every joint transition: (ids, target locations, target vars, resets, guard text)."""
        procs = self.net.processes
        enabled = {}
        for p in procs:
            t = self.templates[p.template]
            enabled[p.name] = [(k, e) for k, e in enumerate(t.edges)
                               if e.source == locs[p.name] and self.holds(e.data_guard, p, env)]
        committed = {p.name for p in procs
                     if self.templates[p.template].location(locs[p.name]).committed}
        chans = {c.name: c for c in self.net.channels}

        def ok(parts):
            return not committed or any(p.name in committed for p, _, _ in parts)

        out = []
        for p in procs:
            for k, e in enabled[p.name]:
                if e.sync is None or (e.sync.direction == "?" and chans[e.sync.channel].input):
                    if ok([(p, k, e)]):
                        out.append([(p, k, e)])
                    continue
                if e.sync.direction != "!":
                    continue
                ch = chans[e.sync.channel]
                others = []
                for q in procs:
                    if q.name == p.name:
                        continue
                    rs = [(q, k2, e2) for k2, e2 in enabled[q.name]
                          if e2.sync is not None and e2.sync.direction == "?"
                          and e2.sync.channel == ch.name]
                    others.append(rs)
                if ch.broadcast:
                    for combo in itertools.product(*[rs for rs in others if rs]):
                        parts = [(p, k, e), *combo]
                        if ok(parts):
                            out.append(parts)
                else:
                    for rs in others:
                        for r in rs:
                            if ok([(p, k, e), r]):
                                out.append([(p, k, e), r])
        return [self._fire(parts, locs, env) for parts in out]

    def _fire(self, parts, locs, env):
        env2 = dict(env)
        locs2 = dict(locs)
        resets = []
        guards = []
        for p, _k, e in parts:
            for c in e.clock_guard:
                guards.append(self._atom_text(c, p, env))
        for p, _k, e in parts:
            t = self.templates[p.template]
            for u in e.updates:
                if isinstance(u, Reset):
                    local = any(c.name == u.clock for c in t.clocks)
                    resets.append((f"{p.name}.{u.clock}" if local else u.clock,
                                   self.value(u.value, p, env2)))
                else:
                    assert isinstance(u, Assign) and isinstance(u.target, Ref)
                    local = any(d.name == u.target.name for d in t.ints)
                    name = f"{p.name}.{u.target.name}" if local else u.target.name
                    env2[name] = self.value(u.value, p, env2)
            locs2[p.name] = e.target
        ids = tuple(
            f"{p.name}.{e.name}" if e.name else f"{p.name}.e{k}" for p, k, e in parts)
        return ids, locs2, env2, tuple(resets), tuple(sorted(guards))

    def _atom_text(self, c: ClockConstraint, p, env) -> str:
        t = self.templates[p.template]

        def q(name):
            return f"{p.name}.{name}" if any(x.name == name for x in t.clocks) else name
        lhs = q(c.x.name) if c.y is None else f"{q(c.x.name)} - {q(c.y.name)}"
        return f"{lhs} {c.op} {self.value(c.bound, p, env)}"


def _system_view(system: System, state):
    locs, vals = state
    names = {p.name: p.location_names[li] for p, li in zip(system.processes, locs)}
    return names, dict(zip(system.var_names, vals))


def _system_joints(system: System, state):
    out = []
    for j in system.transitions(state):
        locs, env = _system_view(system, j.target)
        resets = tuple((system.clock_names[ci], v) for ci, v in j.resets)
        guards = []
        for fe in j.edges:
            for atom, (xi, yi, op, fn) in zip(fe.edge.clock_guard, fe.clock_atoms):
                lhs = system.clock_names[xi] if yi == 0 else \
                    f"{system.clock_names[xi]} - {system.clock_names[yi]}"
                guards.append(f"{lhs} {op} {fn(state[1])}")
        out.append((j.ids, locs, env, resets, tuple(sorted(guards))))
    return out


def _key(item):
    ids, locs, env, resets, guards = item
    return (ids, tuple(sorted(locs.items())), tuple(sorted(env.items())), resets, guards)


@given(st.data())
def test_transitions_agree_with_a_reference_semantics(data):
    net = data.draw(networks(processes=(1, 3)), label="network")
    params = data.draw(parameter_valuations(net), label="params")
    trace = data.draw(timed_traces(net, params, inputs=True), label="trace")
    system = System(net, params)
    sem = ConcreteSemantics(system)
    ref = Reference(net, params)
    (s,) = sem.initial_states()
    states = [s]
    for step in trace:
        s = sem.delay(s, step["delay"])
        if step["edges"]:
            (j,) = [j for j in sem.enabled(s) if j.ids == step["edges"]]
            s = sem.fire(s, j)
            states.append(s)
    for s in states:
        mine = sorted(map(_key, _system_joints(system, s.discrete)))
        theirs = sorted(map(_key, ref.joints(*_system_view(system, s.discrete))))
        assert mine == theirs
        # may_delay: no urgent/committed location and no enabled urgent synchronisation
        locs, _ = _system_view(system, s.discrete)
        urgentish = any(
            ref.templates[p.template].location(locs[p.name]).urgent
            or ref.templates[p.template].location(locs[p.name]).committed
            for p in net.processes)
        chans = {c.name: c for c in net.channels}
        urgent_sync = any(
            len(j.edges) >= 1 and j.kind in ("binary", "broadcast")
            and chans[j.edges[0].edge.sync.channel].urgent
            for j in system.transitions(s.discrete))
        assert system.may_delay(s.discrete) == (not urgentish and not urgent_sync)


@given(st.data())
def test_concrete_successors_satisfy_invariants(data):
    net = data.draw(networks(processes=(1, 2)), label="network")
    params = data.draw(parameter_valuations(net), label="params")
    trace = data.draw(timed_traces(net, params), label="trace")
    system = System(net, params)
    sem = ConcreteSemantics(system)
    (s,) = sem.initial_states()
    for step in trace:
        assert sem.can_delay(s, step["delay"])
        s = sem.delay(s, step["delay"])
        assert satisfies(s.clocks, system.invariant(s.discrete))
        for j, s2 in sem.successors(s):
            assert satisfies(s2.clocks, system.invariant(s2.discrete))
            assert all(c >= 0 for c in s2.clocks)
        if step["edges"]:
            (j,) = [j for j in sem.enabled(s) if j.ids == step["edges"]]
            s = sem.fire(s, j)
    assert isinstance(s, ConcreteState)


def test_range_error_raised_where_the_edge_is_taken():
    """The same edge with the guard reachable (invariant x <= 15): the supervisor raises when
    it takes the edge at x = 10, and neither engine gives a verdict."""
    net = NetworkBuilder("lazy2")
    n = net.int("n", 0, 3, 3)
    t = net.template("T")
    x = t.clock("x")
    t.location("L0", initial=True, invariant=x <= 15)
    t.edge("L0", "L0", guard=x >= 10, assign=[(n, n + 1)])
    net.process("P", t)
    model = net.build()
    from tafsm.runtime import Supervisor
    from verification import smt, zones

    sup = Supervisor(model)
    with pytest.raises(RangeError, match="n = 4 is outside its range"):
        sup.run(until=100)
    assert sup.time == 10
    for engine in (zones, smt):
        r = engine.check(model, "A[] n == 3")
        assert r.status == "UNKNOWN" and "outside its range" in r.reason
