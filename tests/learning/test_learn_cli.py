"""``tafsm learn``: exit codes and one-line errors for bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tafsm.cli import main


def test_predict_ok_and_outside_domain(example_model, capsys) -> None:
    from plants.learning.weights import load_npz

    w = load_npz(example_model.npz)
    mid = 0.5 * (w.domain_lo + w.domain_hi)
    x = ",".join(repr(float(v)) for v in mid)
    assert main(["learn", "predict", "--model", str(example_model.npz), "--x", x, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(doc["predictions"][0], w.predict(mid), rtol=1e-12)
    far = mid.copy()
    far[4] = w.domain_hi[4] + 1.0
    x = ",".join(repr(float(v)) for v in far)
    assert main(["learn", "predict", "--model", str(example_model.npz), "--x", x]) == 1
    assert "outside the declared domain" in capsys.readouterr().out


@pytest.mark.parametrize("args, msg", [
    (["--x", "1,2,3"], "3 columns"),
    (["--x", "1,a"], "not a comma-separated"),
    ([], "exactly one of --x and --input"),
])
def test_predict_bad_input(example_model, capsys, args, msg) -> None:
    assert main(["learn", "predict", "--model", str(example_model.npz), *args]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1


def test_bad_files_exit_2(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    assert main(["learn", "predict", "--model", str(bad), "--x", "1"]) == 2
    assert "bad.npz" in capsys.readouterr().err
    assert main(["learn", "train", "--dataset", str(tmp_path / "none.npz"),
                 "--out-dir", str(tmp_path)]) == 2
    assert "no such dataset" in capsys.readouterr().err
    cfg = tmp_path / "c.toml"
    cfg.write_text("[scenario]\nw0_std_dps = [1.0, -2.0, 1.0]\n")
    assert main(["learn", "dataset", "--n", "2", "--out", str(tmp_path / "d.npz"),
                 "--config", str(cfg), "--quiet"]) == 2
    assert "scenario.w0_std_dps[1]" in capsys.readouterr().err
    assert main(["learn", "dataset", "--n", "0", "--out", str(tmp_path / "d.npz")]) == 2
    assert not (tmp_path / "d.npz").exists()


def test_dataset_train_predict_roundtrip(tmp_path, capsys) -> None:
    cfg = tmp_path / "tiny.toml"
    cfg.write_text("[transient]\nT_hi = 12.0\nT_lo = 2.0\ne_max_deg = 90.0\n[sa]\nchains = 2\niterations = 1\n"
                   "[train]\nhidden = [8]\nepochs = 5\n")
    out = tmp_path / "t.npz"
    assert main(["learn", "dataset", "--n", "12", "--out", str(out), "--config", str(cfg),
                 "--workers", "1", "--backend", "numpy", "--quiet"]) == 0
    assert main(["learn", "train", "--dataset", str(out), "--out-dir", str(tmp_path),
                 "--config", str(cfg), "--json"]) == 0
    capsys.readouterr()
    model = tmp_path / "t_ftheta.npz"
    assert model.exists() and (tmp_path / "t_ftheta.onnx").exists()
    assert main(["learn", "tables", "--transient", str(out), "--model", str(model),
                 "--config", str(cfg)]) == 0
    text = capsys.readouterr().out
    assert "Terminal rate statistics" in text and "Mission compliance" in text
    assert main(["learn", "train", "--dataset", str(out), "--out-dir", str(tmp_path),
                 "--name", "t"]) == 2
    assert "overwrite" in capsys.readouterr().err
