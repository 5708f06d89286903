"""The AUV pair under its formation supervisor: proved model, loss of formation, regroup."""

from __future__ import annotations

import pytest

from plants.closedloop.auv import AUV_BINDINGS, auv_mission
from plants.closedloop.bindings import Bindings
from plants.closedloop.conformance import conformance
from plants.closedloop.errors import BindingError
from plants.closedloop.runner import simulate
from plants.closedloop.scenario import Fault


def test_the_auv_mission_model_is_proved() -> None:
    from verification.check import check_queries

    res = check_queries(auv_mission())
    assert [(r.requirement, r.status) for r in res] == [("AUV-S1", "PROVED"),
                                                         ("AUV-L1", "PROVED")]


def test_formation_lost_regroup_and_surface() -> None:
    net = auv_mission(transit=1, hold=2, regroup=1, surface=1)
    run = simulate(net, bindings=AUV_BINDINGS, seed=1,
                   faults=[Fault("Formation", 1, 0.5, 0.5, (0.0, 3.0, 0.0))])
    assert run.complete and run.ended and run.failure is None
    locs = [p["location"] for p in run.phases]
    assert locs[:4] == ["Transit", "Formation", "Regroup", "Formation"] and locs[-1] == "End"
    assert run.events[0]["event"] == "formation_lost" and run.events[0]["value"] > 0.05
    # before the fault the formation was held within 5 cm
    assert run.phases[0]["exit_formation_error_m"] < 0.05
    rep = conformance(net, run)
    assert rep["replay"]["ok"]
    names = {c["envelope"]: c for c in rep["envelopes"]["checks"]}
    assert names["phase_s[Formation]"]["ok"] and names["phase_s[Regroup]"]["ok"]
    # the recording interval changes how the steps are split into calls, not the result
    again = simulate(net, bindings=AUV_BINDINGS, seed=1, record_dt=0.05,
                     faults=[Fault("Formation", 1, 0.5, 0.5, (0.0, 3.0, 0.0))])
    assert [p["energy_J"] for p in again.phases] == [p["energy_J"] for p in run.phases]
    assert again.events == run.events


def test_auv_laws_need_the_auv_vehicle() -> None:
    b = dict(AUV_BINDINGS, vehicle="spacecraft")
    with pytest.raises(BindingError, match="does not drive a spacecraft"):
        Bindings.from_dict(b)
