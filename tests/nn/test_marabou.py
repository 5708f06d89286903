"""Cross-check with Marabou on the test networks (skipped when maraboupy is missing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from verification.nn import check, read_vnnlib
from verification.nn.marabou import available, marabou_check, marabou_network
from verification.nn.onnx_io import save_onnx

from ._nets import random_net

_OK, _WHY = available()


@pytest.mark.skipif(not _OK, reason=_WHY or "maraboupy available")
@pytest.mark.parametrize("offset", [1.0, -0.01])
def test_marabou_agrees(tmp_path: Path, offset: float) -> None:
    net = random_net([2, 6, 1], 4, contract=False)
    save_onnx(net, str(tmp_path / "n.onnx"))
    top = float(net.evaluate(np.random.default_rng(0).uniform(-1, 1, (5000, 2))).max())
    (tmp_path / "p.vnnlib").write_text(
        "(declare-const X_0 Real)(declare-const X_1 Real)(declare-const Y_0 Real)"
        "(assert (>= X_0 -1))(assert (<= X_0 1))(assert (>= X_1 -1))(assert (<= X_1 1))"
        f"(assert (>= Y_0 {top + offset!r}))")
    ours = check(net, read_vnnlib(str(tmp_path / "p.vnnlib"))).status
    theirs = marabou_check(net, str(tmp_path / "p.vnnlib"))["status"]
    assert ours == theirs


def test_the_network_given_to_marabou_is_the_same_function() -> None:
    net = random_net([3, 8, 8, 2], 5, contract=True)
    flat = marabou_network(net)
    assert not flat.pre and not flat.post
    X = np.random.default_rng(1).uniform(-1, 1, (500, 3))
    np.testing.assert_allclose(flat.evaluate(X), net.evaluate(X), rtol=1e-9, atol=1e-9)


def test_adapter_reports_why_it_is_unavailable() -> None:
    ok, why = available()
    assert ok or "maraboupy" in why
