"""Networks from .npz and ONNX (ours, onnx.helper, torch.onnx.export); bad input names its
element; the CLI's exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from verification.nn import NNError, load_network, load_npz, parse_vnnlib, save_npz
from verification.nn.onnx_io import load_onnx, save_onnx

from ._nets import random_net


def test_npz_and_onnx_round_trip_and_onnxruntime_agree(tmp_path: Path) -> None:
    net = random_net([5, 8, 8, 3], 1)
    save_npz(net, str(tmp_path / "f.npz"))
    save_onnx(net, str(tmp_path / "f.onnx"))
    a, b = load_npz(str(tmp_path / "f.npz")), load_onnx(str(tmp_path / "f.onnx"))
    assert a.digest() == net.digest() == b.digest()
    assert a.output_names == net.output_names and np.array_equal(a.domain[0], net.domain[0])
    ort = pytest.importorskip("onnxruntime")
    sess = ort.InferenceSession(str(tmp_path / "f.onnx"))
    X = np.random.default_rng(0).uniform(-1, 1, (20, 5))
    for x in X:
        y = sess.run(None, {"x": x[None, :].astype(np.float32)})[0][0]
        assert np.allclose(y, a.evaluate(x), rtol=1e-4, atol=1e-4)


def test_torch_export_is_read(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    torch.manual_seed(0)
    m = torch.nn.Sequential(torch.nn.Linear(6, 10), torch.nn.ReLU(), torch.nn.Linear(10, 10),
                            torch.nn.ReLU(), torch.nn.Linear(10, 2))
    p = tmp_path / "t.onnx"
    torch.onnx.export(m, (torch.zeros(1, 6),), str(p), input_names=["x"], output_names=["y"],
                      opset_version=17, dynamo=False)
    net = load_onnx(str(p))
    assert [L.relu for L in net.layers] == [True, True, False]
    X = np.random.default_rng(1).normal(size=(10, 6))
    with torch.no_grad():
        ref = m(torch.tensor(X, dtype=torch.float64).to(torch.float32)).double().numpy()
    assert np.allclose(net.evaluate(X), ref, atol=1e-5)


def _onnx_with(tmp_path: Path, node_op: str) -> str:
    from onnx import TensorProto, helper, numpy_helper

    W = numpy_helper.from_array(np.ones((2, 3), np.float32), "W")
    nodes = [helper.make_node("Gemm", ["x", "W"], ["h"], transB=1),
             helper.make_node(node_op, ["h"], ["y"])]
    g = helper.make_graph(nodes, "g", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 3])],
                          [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 2])], [W])
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 13)])
    import onnx

    p = str(tmp_path / f"{node_op}.onnx")
    onnx.save(m, p)
    return p


def test_bad_networks_name_the_element(tmp_path: Path) -> None:
    with pytest.raises(NNError, match=r"node 1 \(Sigmoid.*unsupported operator 'Sigmoid'"):
        load_onnx(_onnx_with(tmp_path, "Sigmoid"))
    net = random_net([3, 4, 2], 0)
    arrs = {"format": np.array("tafsm-mlp/1"), "n_layers": np.array(2),
            "W0": net.layers[0].W.astype(np.float32), "b0": net.layers[0].b.astype(np.float32),
            "W1": np.ones((2, 5), np.float32), "b1": np.zeros(2, np.float32),
            "input_mean": np.zeros(3, np.float32), "input_std": np.ones(3, np.float32),
            "output_scale": np.ones(2, np.float32), "output_offset": np.zeros(2, np.float32)}
    np.savez(tmp_path / "shape.npz", **arrs)
    with pytest.raises(NNError, match=r"W1/b1: takes 5 inputs but the previous layer has 4"):
        load_npz(str(tmp_path / "shape.npz"))
    arrs["W1"] = np.ones((2, 4), np.float32)
    arrs["W1"][1, 2] = np.nan
    np.savez(tmp_path / "nan.npz", **arrs)
    with pytest.raises(NNError, match=r"W1/b1: weights has a NaN or infinite entry at \[1, 2\]"):
        load_npz(str(tmp_path / "nan.npz"))
    with pytest.raises(NNError, match="unknown network format"):
        load_network(str(tmp_path / "x.txt"))


@pytest.mark.parametrize("text, msg", [
    ("(declare-const X_0 Real)\n(declare-const Y_0 Real)\n(assert (<= X_0 1)\n", r":3: '\(' is never closed"),
    ("(declare-const X_0 Real)\n(declare-const Y_0 Real)\n(assert (<= X_0 1))\n(assert (>= X_0 0))\n(assert (<= Y_3 0))",
     r":5: undeclared variable 'Y_3'"),
    ("(declare-const X_0 Real)\n(declare-const Y_0 Real)\n(assert (<= X_0 0))\n(assert (>= X_0 1))\n(assert (<= Y_0 0))",
     r"X_0: empty box"),
    ("(declare-const X_0 Real)\n(declare-const Y_0 Real)\n(assert (<= X_0 1))\n(assert (<= Y_0 0))",
     r"X_0 has no lower bound"),
    ("(declare-const X_0 Real)\n(declare-const Y_0 Real)\n(assert (<= X_0 1))\n(assert (>= X_0 0))\n(assert (<= (* Y_0 Y_0) 0))",
     r":5: non-linear product"),
])
def test_bad_vnnlib_names_the_line_or_variable(text: str, msg: str) -> None:
    with pytest.raises(NNError, match=msg):
        parse_vnnlib(text, "p.vnnlib")


def test_vnnlib_disjunction_and_round_trip() -> None:
    from verification.nn.vnnlib import vnnlib_text

    p = parse_vnnlib("(declare-const X_0 Real)(declare-const Y_0 Real)(declare-const Y_1 Real)"
                     "(assert (>= X_0 -0.1))(assert (<= X_0 0.1))"
                     "(assert (or (and (<= Y_0 Y_1)) (and (>= Y_0 3) (< Y_1 2))))")
    assert len(p.cases) == 2 and len(p.cases[1].constraints) == 2
    assert parse_vnnlib(vnnlib_text(p)).cases == p.cases


def test_cli_nn_check_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from types import SimpleNamespace

    from tafsm.cli import main

    def _tafsm(*args: str) -> SimpleNamespace:
        code = main(list(args))
        out = capsys.readouterr()
        return SimpleNamespace(returncode=code, stdout=out.out, stderr=out.err)

    net = random_net([2, 6, 1], 4, contract=False)
    save_onnx(net, str(tmp_path / "n.onnx"))
    X = np.random.default_rng(0).uniform(-1, 1, (5000, 2))
    top = float(net.evaluate(X).max())
    head = ("(declare-const X_0 Real)(declare-const X_1 Real)(declare-const Y_0 Real)"
            "(assert (>= X_0 -1))(assert (<= X_0 1))(assert (>= X_1 -1))(assert (<= X_1 1))")
    (tmp_path / "bad.vnnlib").write_text(head + f"(assert (>= Y_0 {top - 0.01!r}))")
    (tmp_path / "good.vnnlib").write_text(head + f"(assert (>= Y_0 {top + 1.0!r}))")
    (tmp_path / "err.vnnlib").write_text(head + "(assert (>= Z 1))")
    r = _tafsm("nn", "check", str(tmp_path / "n.onnx"), str(tmp_path / "bad.vnnlib"), "--json")
    assert r.returncode == 1, r.stderr
    doc = json.loads(r.stdout)["results"][0]
    assert doc["status"] == "VIOLATED" and doc["replayed"]
    x = np.array(doc["counterexample"]["x"])
    assert net.evaluate(x)[0] >= top - 0.01
    r = _tafsm("nn", "check", str(tmp_path / "n.onnx"), str(tmp_path / "good.vnnlib"))
    assert r.returncode == 0 and "PROVED" in r.stdout
    r = _tafsm("nn", "check", str(tmp_path / "n.onnx"), str(tmp_path / "err.vnnlib"))
    assert r.returncode == 2 and "undeclared variable 'Z'" in r.stderr
    r = _tafsm("nn", "check", str(tmp_path / "missing.onnx"), str(tmp_path / "good.vnnlib"))
    assert r.returncode == 2


def test_vnncomp_style_onnx_matmul_add_flatten(tmp_path: Path) -> None:
    """Input [1, 1, 1, n], Flatten, MatMul + Add biases, Sub/Div normalisation (VNN-COMP)."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    r = np.random.default_rng(3)
    W1 = r.normal(size=(4, 5)).astype(np.float32)   # MatMul: x (1x4) @ W1 (4x5)
    b1 = r.normal(size=5).astype(np.float32)
    W2 = r.normal(size=(5, 2)).astype(np.float32)
    b2 = r.normal(size=2).astype(np.float32)
    mean = np.full(4, 0.25, np.float32)
    std = np.full(4, 2.0, np.float32)
    inits = [numpy_helper.from_array(a, n) for a, n in
             ((W1, "W1"), (b1, "b1"), (W2, "W2"), (b2, "b2"), (mean, "m"), (std, "s"))]
    nodes = [helper.make_node("Sub", ["x", "m"], ["a"]), helper.make_node("Div", ["a", "s"], ["b"]),
             helper.make_node("Flatten", ["b"], ["f"]),
             helper.make_node("MatMul", ["f", "W1"], ["h"]), helper.make_node("Add", ["h", "b1"], ["hb"]),
             helper.make_node("Relu", ["hb"], ["r"]),
             helper.make_node("MatMul", ["r", "W2"], ["o"]), helper.make_node("Add", ["o", "b2"], ["y"])]
    g = helper.make_graph(nodes, "v", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 1, 1, 4])],
                          [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 2])], inits)
    p = str(tmp_path / "v.onnx")
    onnx.save(helper.make_model(g, opset_imports=[helper.make_opsetid("", 13)]), p)
    net = load_onnx(p)
    assert [L.relu for L in net.layers] == [True, False] and [o for o, _ in net.pre] == ["sub", "div"]
    x = r.normal(size=4)
    z = np.maximum(((x - 0.25) / 2.0) @ W1.astype(float) + b1, 0) @ W2.astype(float) + b2
    assert np.allclose(net.evaluate(x), z)
    ort = pytest.importorskip("onnxruntime")
    y = ort.InferenceSession(p).run(None, {"x": x.reshape(1, 1, 1, 4).astype(np.float32)})[0][0]
    assert np.allclose(y, z, atol=1e-4)
