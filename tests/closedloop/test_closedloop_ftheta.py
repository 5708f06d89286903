"""The learning side's example f_θ drives the transient of the closed loop (integration)."""

from __future__ import annotations

import pytest

from plants.closedloop.gains import MLP, PredictorGains
from plants.closedloop.runner import simulate
from tafsm.missions import get_model


@pytest.fixture(scope="module")
def example_npz(tmp_path_factory):  # type: ignore[no-untyped-def]
    examples = pytest.importorskip("plants.learning.examples")
    out = tmp_path_factory.mktemp("ftheta")
    return str(examples.train_example(out, seed=0).npz)


def test_example_f_theta_is_read_and_used_or_refused_with_a_reason(example_npz) -> None:  # type: ignore[no-untyped-def]
    net = MLP(example_npz)
    assert net.W[0].shape[1] == 17 and len(net.output_names) == 5
    run = simulate(get_model("vtxo"), seed=2, horizon=5184000 + 170,
                   gains=PredictorGains(example_npz), backend="python")
    rec = next(r for r in run.trace if r["kind"] == "gains" and r["location"] == "Transient")
    # after the slew the state is inside the predictor's declared domain (target frame)
    assert rec["source"] == "f_theta", rec["reason"]
    assert set(rec["predicted"]) == {"E", "e", "k1", "k2", "T"}
    assert 0.01 < rec["values"][0] < 3 and 0.01 < rec["values"][1] < 3
    assert run.complete
    # the slew itself starts far outside it: NextObject keeps its fixed gains, and asking
    # f_θ there falls back with the reason
    g = PredictorGains(example_npz, keys=("slew",)).gains(
        "slew", _ctx_far())
    assert g.source == "fallback" and "outside the declared domain" in g.reason


def _ctx_far():  # type: ignore[no-untyped-def]
    from plants.closedloop.gains import GainContext

    return GainContext(q0=(0.0, 1.0, 0.0, 0.0))
