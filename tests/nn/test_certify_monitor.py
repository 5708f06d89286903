"""f_θ certification (box splitting, VNN-LIB files, evidence) and the runtime monitor."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from verification.nn import NNError, check, read_vnnlib
from verification.nn.certify import certify
from verification.nn.monitor import EnvelopeMonitor, load_monitor
from verification.nn.network import Layer, ReluNetwork

from ._nets import f32


def _predictor(t_gain: float) -> ReluNetwork:
    """17 inputs -> (E, e, k1, k2, T) with T = 40 + t_gain * relu(x_0 + x_1) (a tight box
    proves it when t_gain is small, and box splitting is needed for mid values)."""
    r = np.random.default_rng(0)
    W0 = np.zeros((6, 17))
    W0[0, :4] = f32(r.uniform(0.1, 0.5, 4))
    W0[1, 0], W0[1, 1] = 1.0, 1.0
    W0[2, 2] = 1.0
    W0[3, 3] = -1.0
    W0[4, 4] = 1.0
    W0[5, 5] = 1.0
    b0 = np.zeros(6)
    W1 = np.zeros((5, 6))
    W1[0, 0] = 1.0
    W1[1, 2] = 1.0
    W1[2, 4], W1[3, 5] = 0.5, 0.25
    W1[4, 1] = t_gain
    b1 = np.array([0.0, 0.0, 1.0, 1.0, 40.0])
    return ReluNetwork([Layer(W0, b0, True), Layer(W1, b1, True)],
                       pre=[("sub", np.zeros(17)), ("div", np.ones(17))],
                       post=[("mul", np.ones(5)), ("add", np.zeros(5))],
                       output_names=["E_J", "e_deg", "k1", "k2", "T_s"],
                       domain=(-np.ones(17), np.ones(17)))


def test_certify_proves_and_monitor_uses_the_boxes(tmp_path: Path) -> None:
    net = _predictor(12.0)   # T in [40, 64]: holds
    res = certify(net, (8, 72), net.domain, str(tmp_path), max_boxes=8)
    assert res.status == "PROVED" and res.fraction_proved == pytest.approx(1.0)
    props = sorted(p.name for p in (tmp_path / "props").iterdir())
    assert props == sorted(f"{n}.vnnlib" for n in ("T_low", "T_high", "k1_low", "k1_high",
                                                   "k2_low", "k2_high"))
    for p in (tmp_path / "props").iterdir():   # the files re-check with our own engine
        assert check(net, read_vnnlib(str(p))).status == "PROVED"
    mon = load_monitor(net, str(tmp_path / "certificate.json"), {"k1": 1.0, "k2": 1.0, "T": 48})
    d = mon.decide(np.zeros(17))
    assert d.use_prediction and d.T_rounded == 40 and d.box is not None
    x = np.zeros(17)
    x[3] = 1.5   # outside the domain
    d = mon.decide(x)
    assert not d.use_prediction and "outside every certified box" in d.reason
    assert d.values == {"k1": 1.0, "k2": 1.0, "T": 48.0} and d.T_rounded == 48
    assert json.loads(json.dumps(d.to_json()))["reason"] == d.reason
    d = mon.decide(np.full(17, np.nan))
    assert not d.use_prediction and "NaN" in d.reason


def test_certify_finds_replayed_counterexample(tmp_path: Path) -> None:
    net = _predictor(30.0)   # T up to 100 > 72
    res = certify(net, (8, 72), net.domain, str(tmp_path), max_boxes=16)
    assert res.status == "VIOLATED"
    ce = res.doc["counterexamples"]["T_high"]
    assert net.evaluate(np.array(ce["x"]))[4] > 72
    assert 0.0 < res.fraction_proved < 1.0     # box splitting proves part of the domain
    doc = json.loads((tmp_path / "certificate.json").read_text())
    assert doc["status"] == "VIOLATED" and doc["u2_interval"] == [8, 72]


def test_monitor_refuses_mismatched_network_and_bad_fallback() -> None:
    net = _predictor(12.0)
    res = certify(net, (8, 72), net.domain, None, max_boxes=2)
    with pytest.raises(NNError, match="network_sha256"):
        EnvelopeMonitor(_predictor(11.0), res.doc, {"k1": 1, "k2": 1, "T": 48})
    with pytest.raises(NNError, match="k2 = 3.0 outside"):
        EnvelopeMonitor(net, res.doc, {"k1": 1, "k2": 3.0, "T": 48})
    with pytest.raises(NNError, match="ceil\\(T\\)"):
        EnvelopeMonitor(net, res.doc, {"k1": 1, "k2": 1, "T": 72.5})


def test_trained_example_from_the_learning_package(tmp_path: Path) -> None:
    ex_mod = pytest.importorskip("plants.learning.examples",
                                 reason="plants.learning (issue 9) not available")
    ex = ex_mod.train_example(tmp_path / "ex", seed=0)
    from verification.nn import load_npz
    from verification.nn.onnx_io import load_onnx

    a, b = load_npz(str(ex.npz)), load_onnx(str(ex.onnx))
    x = 0.5 * (a.domain[0] + a.domain[1])
    assert np.allclose(a.evaluate(x), b.evaluate(x), rtol=1e-5, atol=1e-4)
    res = certify(a, (8, 72), a.domain, str(tmp_path / "cert"), max_boxes=4)
    assert res.status in ("PROVED", "VIOLATED", "UNKNOWN")
    for ce in res.doc["counterexamples"].values():   # every counterexample replays
        y = a.evaluate(np.array(ce["x"]))
        assert np.allclose(y, ce["y"])


@pytest.mark.slow
def test_u2_interval_from_the_synthesis() -> None:
    from tafsm.missions import get_model
    from verification.nn.certify import u2_interval

    info = u2_interval(get_model("vtxo"))
    assert info["interval"] == [8, 72] and info["complete"]


def test_cli_nn_certify(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tafsm.cli import main
    from verification.nn import save_npz

    save_npz(_predictor(12.0), str(tmp_path / "ok.npz"))
    save_npz(_predictor(30.0), str(tmp_path / "bad.npz"))
    base = ["nn", "certify", "vtxo", "--u2", "8:72", "--max-boxes", "4"]
    assert main([*base, "--net", str(tmp_path / "ok.npz"), "--out", str(tmp_path / "o1")]) == 0
    doc = json.loads((tmp_path / "o1" / "certificate.json").read_text())
    assert doc["status"] == "PROVED" and doc["model"] == "vtxo" and doc["fraction_proved"] == 1.0
    assert "PROVED: 1.000000 of the domain" in capsys.readouterr().out
    assert main([*base, "--net", str(tmp_path / "bad.npz"), "--out", str(tmp_path / "o2"),
                 "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["status"] == "VIOLATED"
    assert main([*base[:3], "--u2", "9", "--net", str(tmp_path / "ok.npz"),
                 "--out", str(tmp_path / "o3")]) == 2
    (tmp_path / "dom.json").write_text('{"lo": [0, 0], "hi": [1, 1]}')
    assert main([*base, "--net", str(tmp_path / "ok.npz"), "--domain", str(tmp_path / "dom.json"),
                 "--out", str(tmp_path / "o4")]) == 2
    assert "17 entries" in capsys.readouterr().err


def test_a_certificate_with_no_proved_box_always_falls_back(tmp_path):
    """A certification that proved nothing is still a valid certificate: the monitor loads it
    and never uses a prediction (found with the example f_θ, whose T exceeds 72 s)."""
    import numpy as np

    from verification.nn.monitor import EnvelopeMonitor
    from verification.nn.network import Layer, ReluNetwork

    rng = np.random.default_rng(0)
    net = ReluNetwork([Layer(rng.normal(size=(4, 3)), rng.normal(size=4), True),
                       Layer(rng.normal(size=(5, 4)), rng.normal(size=5), True)])
    cert = {"format": "tafsm-nn-certificate/1", "network_sha256": net.digest(),
            "u2_interval": [8, 72], "outputs": {"k1": 2, "k2": 3, "T": 4}, "proved_boxes": []}
    mon = EnvelopeMonitor(net, cert, {"k1": 0.1, "k2": 0.4, "T": 48.0})
    d = mon.decide(np.zeros(3))
    assert not d.use_prediction and d.values["T"] == 48.0
    assert "outside every certified box" in d.reason
