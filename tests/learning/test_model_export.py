"""f_θ: positivity by construction, exact export (npz, ONNX), determinism, bad files."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from plants.learning.errors import ModelFileError
from plants.learning.model import FThetaMLP, MLPWeights, load_npz, save_npz


def _torch_from_weights(w: MLPWeights) -> FThetaMLP:
    m = FThetaMLP(w.n_in, [Wi.shape[0] for Wi in w.W[:-1]], w.n_out)
    with torch.no_grad():
        for layer, Wi, bi in zip(m.layers, w.W, w.b, strict=True):
            layer.weight.copy_(torch.from_numpy(Wi))
            layer.bias.copy_(torch.from_numpy(bi))
        m.input_mean.copy_(torch.from_numpy(w.input_mean))
        m.input_std.copy_(torch.from_numpy(w.input_std))
        m.output_scale.copy_(torch.from_numpy(w.output_scale))
        m.output_offset.copy_(torch.from_numpy(w.output_offset))
    return m.eval()


def test_contract_fields(example_model) -> None:
    with np.load(example_model.npz, allow_pickle=False) as z:
        assert str(z["format"]) == "tafsm-mlp/1"
        L = int(z["n_layers"])
        assert all(z[f"W{i}"].dtype == np.float32 for i in range(L))
        assert z["domain_lo"].dtype == np.float64 and z["domain_lo"].shape == (17,)
        assert list(z["output_names"]) == ["E_J", "e_deg", "k1", "k2", "T_s"]
        assert np.all(z["input_std"] > 0) and np.all(z["output_scale"] > 0)
    w = load_npz(example_model.npz)
    assert "dataset_sha256" in w.meta and "code" in w.meta and w.meta["seed"] == 0


def test_onnx_matches_torch_and_numpy(example_model) -> None:
    import onnx
    import onnxruntime as ort

    model = onnx.load(str(example_model.onnx))
    ops = [n.op_type for n in model.graph.node]
    assert ops[:2] == ["Sub", "Div"] and ops[-2:] == ["Mul", "Add"]
    assert ops[2:-2] == ["Gemm", "Relu"] * 3
    assert model.opset_import[0].version >= 13
    w = load_npz(example_model.npz)
    m = _torch_from_weights(w)
    sess = ort.InferenceSession(str(example_model.onnx), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(3)
    X = rng.uniform(w.domain_lo, w.domain_hi, size=(50, 17)).astype(np.float32)
    for x in X:
        y_onnx = sess.run(None, {"x": x[None, :]})[0][0]
        with torch.no_grad():
            y_torch = m(torch.from_numpy(x[None, :])).numpy()[0]
        np.testing.assert_allclose(y_onnx, y_torch, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(w.predict(x.astype(np.float64)), y_torch, rtol=1e-5,
                                   atol=1e-5)


@settings(max_examples=40)
@given(x=arrays(np.float64, 17, elements=st.floats(-1e6, 1e6, allow_nan=False)))
def test_gains_positive_for_any_input(example_model, x) -> None:
    w = load_npz(example_model.npz)
    y = w.predict(x)
    # the paper's strict bounds 0.01 < k and 7.2 s < T hold by construction (float32 floors
    # rounded up), which is what the certification proves against
    assert y[2] > 0.01 and y[3] > 0.01
    assert y[4] > 7.2 and np.all(y >= 0.0)


def test_same_seed_same_bytes(example_model, tmp_path) -> None:
    from plants.learning.examples import train_example

    again = train_example(tmp_path, seed=0)
    za, zb = np.load(again.npz), np.load(example_model.npz)
    assert [k for k in za.files if not np.array_equal(za[k], zb[k])] == []
    assert again.npz.read_bytes() == example_model.npz.read_bytes()
    assert again.onnx.read_bytes() == example_model.onnx.read_bytes()


def test_bad_weight_files(example_model, tmp_path) -> None:
    w = load_npz(example_model.npz)
    trunc = tmp_path / "trunc.npz"
    trunc.write_bytes(example_model.npz.read_bytes()[:500])
    with pytest.raises(ModelFileError, match="trunc.npz"):
        load_npz(trunc)
    bad = MLPWeights([x.copy() for x in w.W], [x.copy() for x in w.b], w.input_mean,
                     w.input_std, w.output_scale, w.output_offset, w.input_names,
                     w.output_names, w.domain_lo, w.domain_hi, w.meta)
    bad.W[1] = bad.W[1][:, :5]
    with pytest.raises(ModelFileError, match="W1"):
        save_npz(bad, tmp_path / "bad.npz")
    assert not (tmp_path / "bad.npz").exists()
    neg = tmp_path / "neg.npz"
    with zipfile.ZipFile(example_model.npz) as zin, zipfile.ZipFile(neg, "w") as zout:
        for item in zin.namelist():
            data = zin.read(item)
            if item == "output_scale.npy":
                import io
                buf = io.BytesIO()
                np.lib.format.write_array(buf, -w.output_scale)
                data = buf.getvalue()
            zout.writestr(item, data)
    with pytest.raises(ModelFileError, match="output_scale"):
        load_npz(neg)
    with pytest.raises(ModelFileError, match="features"):
        w.predict(np.zeros(16))
