"""Gain sources: fixed tables and f_θ (contract file), with domain, C_dom and monitor checks."""

from __future__ import annotations

import json

import numpy as np
import pytest

from plants.closedloop.errors import BindingError
from plants.closedloop.gains import GainContext, PredictorGains
from plants.closedloop.runner import simulate
from tafsm.missions import get_model

IN = ["q0_w", "q0_x", "q0_y", "q0_z", "w0_x", "w0_y", "w0_z", "w_1", "w_2", "w_3",
      "qf_w", "qf_x", "qf_y", "qf_z", "wf_x", "wf_y", "wf_z"]


def write_fθ(path, k1: float = 0.8, k2: float = 1.5, T: float = 30.0, lo: float = -1.5,
             drop: str | None = None) -> str:  # type: ignore[no-untyped-def]
    """A 17-4-5 contract network whose outputs are constants (E, e, k1, k2, T)."""
    rng = np.random.default_rng(0)
    d = {"format": np.array("tafsm-mlp/1"), "n_layers": np.array(2),
         "W0": (0.1 * rng.normal(size=(4, 17))).astype(np.float32),
         "b0": np.zeros(4, np.float32),
         "W1": np.zeros((5, 4), np.float32),
         "b1": np.array([0.5, 0.1, k1, k2, T], np.float32),
         "input_mean": np.zeros(17, np.float32), "input_std": np.ones(17, np.float32),
         "output_scale": np.ones(5, np.float32), "output_offset": np.zeros(5, np.float32),
         "input_names": np.array(IN), "output_names": np.array(["E", "e", "k1", "k2", "T"]),
         "domain_lo": np.full(17, lo), "domain_hi": np.full(17, 1.5),
         "meta_json": np.array(json.dumps({"test": True}))}
    if drop:
        del d[drop]
    np.savez(path, **d)
    return str(path)


def test_prediction_used_inside_domain_and_constraints(tmp_path) -> None:  # type: ignore[no-untyped-def]
    g = PredictorGains(write_fθ(tmp_path / "f.npz"))
    pg = g.gains("transient", GainContext())
    assert pg.source == "f_theta" and pg.values[:2] == pytest.approx((0.8, 1.5))
    assert pg.T == pytest.approx(30.0)
    assert g.gains("science", GainContext()).source == "fixed"


def test_fallback_reasons(tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = PredictorGains(write_fθ(tmp_path / "a.npz", lo=0.5)).gains("transient", GainContext())
    assert out.source == "fallback" and "outside the declared domain" in out.reason
    assert out.values[:2] == (1.0, 2.0)  # the fixed transient gains
    bad = PredictorGains(write_fθ(tmp_path / "b.npz", k1=5.0)).gains("transient", GainContext())
    assert bad.source == "fallback" and "C_dom" in bad.reason and "(0.01, 3)" in bad.reason
    mon = PredictorGains(write_fθ(tmp_path / "c.npz"), monitor=lambda x: (False, "not here"))
    assert mon.gains("transient", GainContext()).reason == "monitor: not here"


def test_malformed_weights_name_the_field(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(BindingError, match="missing field 'input_std'"):
        PredictorGains(write_fθ(tmp_path / "d.npz", drop="input_std"))
    with pytest.raises(BindingError, match="no such"):
        PredictorGains(str(tmp_path / "nope.npz"))


def test_verification_monitor_certificate_drives_the_choice(tmp_path) -> None:  # type: ignore[no-untyped-def]
    network = pytest.importorskip("verification.nn.network")
    path = write_fθ(tmp_path / "e.npz")
    net = network.load_npz(path)
    y = net.evaluate(np.r_[1.0, np.zeros(9), 1.0, np.zeros(6)])

    def cert(lo: float, hi: float) -> str:
        c = {"format": "tafsm-nn-certificate/1", "network_sha256": net.digest(),
             "u2_interval": [8, 72], "outputs": {"k1": 2, "k2": 3, "T": 4},
             "proved_boxes": [{"lo": [lo] * 17, "hi": [hi] * 17,
                               "out_lo": list(y - 1e-3), "out_hi": list(y + 1e-3)}]}
        p = tmp_path / f"cert{lo}.json"
        p.write_text(json.dumps(c))
        return str(p)

    inside = PredictorGains(path, certificate=cert(-1.5, 1.5)).gains("transient", GainContext())
    assert inside.source == "f_theta" and "certified box 0" in inside.reason
    outside = PredictorGains(path, certificate=cert(0.9, 1.5)).gains("transient", GainContext())
    assert outside.source == "fallback" and "outside every certified box" in outside.reason


def test_closed_loop_logs_the_gain_source(tmp_path) -> None:  # type: ignore[no-untyped-def]
    g = PredictorGains(write_fθ(tmp_path / "f.npz"))
    run = simulate(get_model("vtxo"), seed=2, horizon=5184000 + 170, gains=g,
                   backend="python")
    recs = [r for r in run.trace if r["kind"] == "gains" and r["location"] == "Transient"]
    assert recs and recs[0]["source"] in ("f_theta", "fallback")
    tr = next(p for p in run.phases if p["location"] == "Transient")
    assert tr["gains_source"] == recs[0]["source"]
