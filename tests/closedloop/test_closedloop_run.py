"""Co-simulation: bindings, exact supervisor time, time-scale policies, faults and recovery,
bad input (each stops the run with a specific report and keeps the partial trace)."""

from __future__ import annotations

import copy
import json
from fractions import Fraction

import numpy as np
import pytest

from plants.closedloop.bindings import VTXO_BINDINGS, Bindings
from plants.closedloop.conformance import conformance, replay_run
from plants.closedloop.errors import BindingError
from plants.closedloop.runner import simulate
from plants.closedloop.scenario import Fault, ScenarioConfig, sample_scenario
from tafsm.exact import parse_frac
from tafsm.missions import get_model

NET = get_model("vtxo")
T_SCI = 5184000 + 120 + 48  # first science entry with the default u4, u2
#: A calm vehicle (disturbance bias below the paper's bound) for the nominal-path tests; with
#: the full bias the SMC's steady error reaches 0.18° in some draws and raises accuracy_lost.
PY = {"backend": "python", "config": ScenarioConfig(bias_max=1e-4)}


def _b(**phase_changes: dict) -> dict:
    b = copy.deepcopy(VTXO_BINDINGS)
    for loc, ch in phase_changes.items():
        if ch is None:
            del b["phases"][loc]
        else:
            b["phases"][loc].update(ch)
    return b


def test_nominal_first_target_conforms_and_times_are_exact() -> None:
    run = simulate(NET, seed=5, horizon=T_SCI + 100, **PY)
    assert run.complete and not run.ended and run.failure is None
    assert [p["location"] for p in run.phases] == [
        "Commissioning", "NextObject", "Transient", "Science"]
    # supervisor edges at exactly the model's instants (exact rationals, not plant floats)
    edges = [(r["time"], r["edges"]) for r in run.supervisor_records() if r["kind"] == "edge"]
    assert edges == [("5184000", ["Mission.k04"]), ("5184120", ["Mission.k42"]),
                     (str(T_SCI), ["Mission.k23"])]
    assert run.end_time == str(T_SCI + 100)
    rep = conformance(NET, run)
    assert rep["conforms"], rep
    # the slew converged: the transient's exit error is within the alignment envelope
    tr = run.phases[2]
    assert tr["exit_pointing_deg"] < 0.18
    assert run.phases[1]["max_pointing_deg"] > 1.0  # the slew really slewed
    assert run.trace[-1]["kind"] == "end" and run.trace[-1]["complete"] is True


def test_skip_phase_integrates_nothing_and_holds_the_state() -> None:
    run = simulate(NET, seed=5, horizon=5184000, **PY)
    assert run.phases[0]["location"] == "Commissioning"
    assert run.phases[0]["steps"] == 0 and run.plant_steps == 0
    sc = sample_scenario(5)
    assert run.phases[0]["exit_pointing_deg"] == pytest.approx(0.0, abs=1e-12)
    assert run.scenario["q0"] == sc.q0.tolist()


def test_full_rate_step_count_and_window_and_coarse_policies() -> None:
    full = simulate(NET, seed=2, horizon=T_SCI + 200, **PY)
    assert full.phases[3]["steps"] == 2000  # 200 s at dt = 0.1 s
    win = simulate(NET, seed=2, horizon=T_SCI + 200,
                   bindings=_b(Science={"rate": "window:50"}), **PY)
    assert win.phases[3]["steps"] == 500
    coarse = simulate(NET, seed=2, horizon=T_SCI + 200,
                      bindings=_b(Science={"rate": "coarse:2"}), **PY)
    assert coarse.phases[3]["steps"] == 1000
    # same law at twice the step: the science error agrees to a few thousandths of a degree
    assert coarse.phases[3]["max_pointing_deg"] == pytest.approx(
        full.phases[3]["max_pointing_deg"], abs=5e-3)
    # supervisor time is the same whatever the plant rate
    assert [r["time"] for r in win.supervisor_records()] == [
        r["time"] for r in full.supervisor_records()]


def test_a_fault_window_reopens_full_rate_inside_a_window_phase() -> None:
    f = Fault("Science", 1, 100.0, 20.0, (0.0, 0.0, 0.0))
    win = simulate(NET, seed=2, horizon=T_SCI + 200, faults=[f],
                   bindings=_b(Science={"rate": "window:30"}), **PY)
    # [0, 30) s after entry and [100, 150) s (the fault's 20 s + 30 s)
    assert win.phases[3]["steps"] == 300 + 500


def test_segment_splits_do_not_change_the_noise_sequence() -> None:
    """A zero-torque fault splits Science into three segments; the trajectory is identical."""
    a = simulate(NET, seed=4, horizon=T_SCI + 300, **PY)
    b = simulate(NET, seed=4, horizon=T_SCI + 300,
                 faults=[Fault("Science", 1, 100.0, 50.0, (0.0, 0.0, 0.0))], **PY)
    assert a.phases[-1]["exit_pointing_deg"] == b.phases[-1]["exit_pointing_deg"]
    assert a.phases[-1]["energy_J"] == b.phases[-1]["energy_J"]


def test_fault_raises_accuracy_lost_and_the_mission_recovers() -> None:
    f = Fault("Science", 1, 120.0, 60.0, (2e-3, 0.0, 0.0))
    run = simulate(NET, seed=1, horizon=5186000, faults=[f], **PY)
    assert len(run.events) == 1
    ev = run.events[0]
    assert ev["event"] == "accuracy_lost" and ev["value"] > 0.18
    # the event is delivered on the plant's control grid, exactly
    off = parse_frac(ev["time"]) - T_SCI
    assert (off * 10).denominator == 1 and off > 120
    locs = [p["location"] for p in run.phases]
    assert locs[3:7] == ["Science", "Stabilization", "Transient", "Science"]
    assert run.phases[6]["max_pointing_deg"] < 0.18  # re-acquired after the recovery
    assert any(p["location"] == "NextObject" and p["obj"] == 2 for p in run.phases)
    inputs = [r for r in run.supervisor_records() if r["kind"] == "input"]
    assert inputs[0]["edges"] == ["Mission.k31"] and inputs[0]["time"] == ev["time"]
    assert conformance(NET, run)["conforms"]


def test_envelope_violation_is_reported_with_its_first_instant() -> None:
    f = Fault("Science", 1, 120.0, 60.0, (0.05, 0.0, 0.0))
    run = simulate(NET, seed=1, horizon=T_SCI + 400, faults=[f], **PY)
    rep = conformance(NET, run)
    assert run.complete and rep["replay"]["ok"] and not rep["conforms"]
    bad = [c for c in rep["envelopes"]["checks"] if not c["ok"]]
    assert bad[0]["envelope"] == "pointing_deg"
    fv = bad[0]["first_violation"]
    assert fv["location"] == "Science"
    assert T_SCI + 120 < parse_frac(fv["time"]) < parse_frac(run.events[0]["time"])


# ---- bad input: the run stops with a specific report, the partial trace is kept -------

def _assert_partial(run, kind: str, location: str) -> None:  # type: ignore[no-untyped-def]
    assert not run.complete and run.failure is not None
    assert run.failure.kind == kind, run.failure
    assert run.failure.location == location
    end = run.trace[-1]
    assert end["kind"] == "end" and end["complete"] is False
    assert end["failure"]["kind"] == kind
    assert replay_run(NET, run)["ok"] or kind == "safe-mode"
    assert not conformance(NET, run)["conforms"]


def test_location_without_binding_stops_the_run() -> None:
    run = simulate(NET, seed=1, bindings=_b(Transient=None), **PY)
    _assert_partial(run, "no-binding", "Transient")
    assert run.failure.time == "5184120" and "Transient" in run.failure.message


def test_undeclared_event_stops_before_the_plant_runs() -> None:
    b = _b()
    b["events"][0]["event"] = "pointing_lost"
    run = simulate(NET, seed=1, bindings=b, **PY)
    _assert_partial(run, "undeclared-event", "Commissioning")
    assert run.failure.value == "pointing_lost" and run.plant_steps == 0


def test_nan_and_divergence_are_reported_with_step_location_value() -> None:
    nan = simulate(NET, seed=1, faults=[Fault("Science", 1, 10.0, 5.0, (float("nan"), 0, 0))],
                   **PY)
    _assert_partial(nan, "non-finite", "Science")
    assert nan.failure.value[0] is None  # NaN reported as JSON null
    assert "plant step" in nan.failure.message
    json.dumps(nan.trace)  # the partial trace stays valid JSON
    div = simulate(NET, seed=1, faults=[Fault("Science", 1, 10.0, 100.0, (50.0, 0, 0))],
                   **PY)
    _assert_partial(div, "diverged", "Science")


def test_event_without_receiver_drives_the_supervisor_to_safe_mode() -> None:
    b = _b()
    b["events"].append({"event": "accuracy_lost", "in": ["Transient"],
                        "signal": "pointing_deg", "above": 0.0, "for_s": 1.0})
    run = simulate(NET, seed=1, bindings=b, **PY)
    _assert_partial(run, "safe-mode", "SafeHold")
    rep = replay_run(NET, run)
    assert not rep["ok"] and "safe mode" in rep["reason"]


def test_non_terminal_end_is_a_deadlock() -> None:
    run = simulate(NET, seed=1, bindings=_b(End={"terminal": False}, Science={"rate": "skip"},
                                            NextObject={"rate": "skip"},
                                            Transient={"rate": "skip"}), **PY)
    _assert_partial(run, "deadlock", "End")


@pytest.mark.parametrize("change, field", [
    ({"law": "bangbang"}, "law"), ({"rate": "coarse:0"}, "rate"), ({"rate": "often"}, "rate"),
    ({"law": "none", "rate": "full"}, "none"), ({"target": "moon"}, "target")])
def test_malformed_bindings_name_the_field(change: dict, field: str) -> None:
    with pytest.raises(BindingError, match=field):
        Bindings.from_dict(_b(Science=change))


def test_numba_and_python_backends_agree() -> None:
    a = simulate(NET, seed=9, horizon=T_SCI + 50, backend="python")
    b = simulate(NET, seed=9, horizon=T_SCI + 50, backend="auto")
    for pa, pb in zip(a.phases, b.phases):
        assert pa["location"] == pb["location"]
        assert pa["energy_J"] == pytest.approx(pb["energy_J"], rel=1e-9, abs=1e-15)
        if pa["max_pointing_deg"] is not None:
            assert pa["max_pointing_deg"] == pytest.approx(pb["max_pointing_deg"], rel=1e-9)
    assert [r["time"] for r in a.supervisor_records()] == [
        r["time"] for r in b.supervisor_records()]


@pytest.mark.slow
def test_full_mission_ends_and_conforms() -> None:
    run = simulate(NET, seed=3)
    assert run.ended and run.end_time == "7896864"
    assert conformance(NET, run)["conforms"]
    assert sum(1 for p in run.phases if p["location"] == "Science") == 8
    assert np.isfinite(run.samples["pointing_deg"]).all()
    assert Fraction(run.end_time) == Fraction(7896864)


def _toy(kind: str):  # type: ignore[no-untyped-def]
    from tafsm.dsl import NetworkBuilder

    net = NetworkBuilder(f"toy-{kind}", time_unit="s")
    ta = net.template("T")
    x = ta.clock("x")
    ta.location("A", invariant=x <= 1, initial=True)
    ta.location("B")
    ta.location("C")
    if kind == "ambiguous":
        ta.edge("A", "B", guard=x >= 1, name="ab")
        ta.edge("A", "C", guard=x >= 1, name="ac")
    else:  # zeno: a loop that never lets time pass
        ta.location("D")
        ta.edge("A", "D", name="ad")
        ta.edge("D", "A", name="da")
    net.process("P", ta)
    return net.build()


def _skip_bindings(locs: list[str]) -> dict:
    return {"process": "P", "phases": {loc: {"law": "none", "rate": "skip",
                                            "terminal": loc in ("B", "C")} for loc in locs}}


def test_ambiguous_choice_and_zeno_loops_stop_the_run() -> None:
    amb = simulate(_toy("ambiguous"), bindings=_skip_bindings(["A", "B", "C"]), **PY)
    assert amb.failure is not None and amb.failure.kind == "ambiguous"
    assert amb.failure.time == "1" and amb.failure.location == "A"
    zeno = simulate(_toy("zeno"), bindings=_skip_bindings(["A", "B", "C", "D"]), **PY)
    assert zeno.failure is not None and zeno.failure.kind == "zeno"
    assert zeno.trace[-1]["complete"] is False


def test_gain_source_without_the_key_stops_the_run() -> None:
    run = simulate(NET, seed=1, bindings=_b(Science={"gains": "nope"}), **PY)
    _assert_partial(run, "gains", "Science")
    assert run.failure.value == "nope"


def _relpos(**rule: float) -> dict:
    b = _b()
    b["relpos"]["enabled"] = True
    if rule:
        b["events"][1].update(rule)
    return b


def test_range_rule_raises_accuracy_lost_on_the_relative_grid() -> None:
    run = simulate(NET, seed=2, horizon=T_SCI + 60, bindings=_relpos(above=0.0, for_s=1.0),
                   **PY)
    ev = run.events[0]
    assert ev["signal"] == "range_error_m" and ev["event"] == "accuracy_lost"
    assert parse_frac(ev["time"]) == T_SCI + 2  # two 1 s relative steps into Science
    assert run.phases[3]["steps"] == 20  # the attitude stopped at the same instant
    assert run.phases[4]["location"] == "Stabilization"
    assert conformance(NET, run)["replay"]["ok"]


def test_attitude_event_rolls_the_relative_channel_back_to_its_instant() -> None:
    f = Fault("Science", 1, 120.0, 60.0, (2e-3, 0.0, 0.0))
    run = simulate(NET, seed=1, horizon=T_SCI + 400, faults=[f], bindings=_relpos(), **PY)
    assert run.events[0]["signal"] == "pointing_deg"
    sci, stab = run.phases[3], run.phases[4]
    assert stab["location"] == "Stabilization" and sci["max_range_error_m"] is not None
    assert stab["max_range_error_m"] is not None and stab["max_range_error_m"] < 1.0
    assert conformance(NET, run)["conforms"]
