r"""f_θ: a fully connected ReLU network with affine normalisation, in torch; exact export.

The network (the f_θ file contract shared with ``verification.nn`` and the closed loop)::

    z0 = (x − input_mean) / input_std
    z_i = relu(W_i z_{i−1} + b_i)                 i = 1 .. L−1
    y  = output_offset + output_scale · relu(W_L z_{L−1} + b_L)

The final ReLU is the paper's non-negative output parameterisation: with
``output_scale > 0`` every output is ≥ ``output_offset`` *by construction*, so the gains
satisfy ``k ≥ k_lo > 0`` and ``T ≥ T_lo`` for any input.  Training minimises the MSE of the
scaled targets ``(y − offset)/scale`` (Adam or NAdam, mini-batches, early stopping on a
validation split); it is deterministic on the CPU for a given seed (one thread, torch's
deterministic algorithms, seeded shuffling).

Files (:func:`save_npz`, :func:`save_onnx`, both written atomically): ``NAME.npz`` with
``format = "tafsm-mlp/1"``, ``n_layers``, ``W0..``, ``b0..`` (float32), ``input_mean``,
``input_std``, ``output_scale``, ``output_offset`` (float32), ``input_names``,
``output_names``, ``domain_lo``, ``domain_hi`` (float64), ``meta_json``; and ``NAME.onnx``
(opset 17, input ``x`` [1, n_in] float32): Sub → Div → (Gemm → Relu)×(L−1) → Gemm → Relu →
Mul → Add.  :func:`load_npz` reads and checks the weights without torch;
:meth:`MLPWeights.predict` is the float64 reference evaluation.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> X = rng.normal(size=(80, 3)); Y = np.abs(X[:, :2]) + 0.5
>>> res = train_mlp(X, Y, floors=[0.01, 0.01], hidden=[8], epochs=30, seed=1)
>>> w = MLPWeights.from_module(res.model, ["a", "b", "c"], ["u", "v"], X.min(0), X.max(0))
>>> bool(np.all(w.predict(rng.normal(size=(5, 3)) * 100) >= 0.01 - 1e-7))
True
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import tempfile
import zipfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from .errors import DatasetError, ModelFileError

__all__ = [
    "FORMAT",
    "FThetaMLP",
    "MLPWeights",
    "TrainResult",
    "atomic_write_bytes",
    "load_npz",
    "npz_bytes",
    "save_npz",
    "save_onnx",
    "train_mlp",
]

FloatArray = NDArray[np.float64]
FORMAT = "tafsm-mlp/1"


class FThetaMLP(torch.nn.Module):
    """The contract's network as a torch module (float32)."""

    def __init__(self, n_in: int, hidden: Sequence[int], n_out: int) -> None:
        super().__init__()
        sizes = [n_in, *[int(h) for h in hidden], n_out]
        self.layers = torch.nn.ModuleList(
            torch.nn.Linear(a, b) for a, b in itertools.pairwise(sizes))
        self.register_buffer("input_mean", torch.zeros(n_in))
        self.register_buffer("input_std", torch.ones(n_in))
        self.register_buffer("output_scale", torch.ones(n_out))
        self.register_buffer("output_offset", torch.zeros(n_out))

    def scaled(self, x: torch.Tensor) -> torch.Tensor:
        """``relu(W_L z_{L−1} + b_L)``: the non-negative scaled output."""
        z = (x - self.input_mean) / self.input_std
        for lin in self.layers[:-1]:
            z = torch.relu(lin(z))
        return torch.relu(self.layers[-1](z))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``y = offset + scale · scaled(x)``."""
        return self.output_offset + self.output_scale * self.scaled(x)


@contextlib.contextmanager
def _deterministic() -> Iterator[None]:
    threads = torch.get_num_threads()
    det = torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    try:
        yield
    finally:
        torch.set_num_threads(threads)
        torch.use_deterministic_algorithms(det)


@dataclass
class TrainResult:
    """Result of :func:`train_mlp`.

    Attributes
    ----------
    model : FThetaMLP (best validation state).
    train_idx, val_idx, test_idx : index arrays of the split.
    test_mse : (n_out,) held-out MSE per output in the outputs' units (squared).
    test_mse_scaled : (n_out,) held-out MSE of the normalised outputs ``y / norm`` (norm: the
        training range of each output unless the caller gives one).
    history : list of ``(epoch, train loss, val loss)``.
    best_epoch : int.
    """

    model: FThetaMLP
    train_idx: NDArray[np.int64]
    val_idx: NDArray[np.int64]
    test_idx: NDArray[np.int64]
    test_mse: FloatArray
    test_mse_scaled: FloatArray
    history: list[tuple[int, float, float]] = field(default_factory=list)
    best_epoch: int = 0


def train_mlp(
    X: ArrayLike, Y: ArrayLike, *, floors: Sequence[float], hidden: Sequence[int] = (64, 64),
    epochs: int = 400, batch_size: int = 64, lr: float = 3e-3, weight_decay: float = 0.0,
    val_fraction: float = 0.2, test_fraction: float = 0.1, patience: int = 40,
    optimizer: str = "adam", seed: int = 0, mse_norm: Sequence[float] | None = None,
) -> TrainResult:
    """Fit f_θ to ``(X, Y)`` (rows are samples); deterministic for a given ``seed``.

    Parameters
    ----------
    X, Y : (n, n_in), (n, n_out)
        Inputs and targets (SI units).
    floors : (n_out,)
        ``output_offset``: the lower bound every output gets by construction; targets below
        it are clipped to it for training.
    hidden, epochs, batch_size, lr, weight_decay, val_fraction, test_fraction, patience,
    optimizer : training settings (``optimizer`` ``"adam"`` or ``"nadam"``).
    seed : int
        Seeds the split, the initial weights and the batch order.
    mse_norm : (n_out,), optional
        Divisors of the errors in :attr:`TrainResult.test_mse_scaled` (default: each
        output's range over the training rows).

    Returns
    -------
    TrainResult
    """
    Xa = np.asarray(X, dtype=np.float64)
    Ya = np.asarray(Y, dtype=np.float64)
    if Xa.ndim != 2 or Ya.ndim != 2 or Xa.shape[0] != Ya.shape[0]:
        raise ValueError(f"X and Y must be (n, n_in) and (n, n_out); got {Xa.shape}, {Ya.shape}")
    if not (np.all(np.isfinite(Xa)) and np.all(np.isfinite(Ya))):
        raise ValueError("X and Y must be finite")
    n, n_in = Xa.shape
    n_out = Ya.shape[1]
    off = np.asarray(floors, dtype=np.float64)
    if off.shape != (n_out,):
        raise ValueError(f"floors must have {n_out} entries")
    rng = np.random.default_rng([int(seed), 7])
    perm = rng.permutation(n)
    n_test = round(test_fraction * n)
    n_val = max(round(val_fraction * n), 1)
    if n - n_test - n_val < 2:
        raise DatasetError(f"{n} samples are too few to train (split: {n_test} test, "
                           f"{n_val} validation)")
    test_idx, val_idx, train_idx = (np.sort(perm[:n_test]), np.sort(perm[n_test:n_test + n_val]),
                                    np.sort(perm[n_test + n_val:]))
    mean = Xa[train_idx].mean(axis=0)
    std = Xa[train_idx].std(axis=0)
    std = np.where(std > 1e-12, std, 1.0)
    Yt = np.maximum(Ya, off) - off
    scale = Yt[train_idx].std(axis=0)
    scale = np.where(scale > 1e-12, scale, 1.0)
    with _deterministic():
        torch.manual_seed(int(seed))
        model = FThetaMLP(n_in, hidden, n_out)
        model.input_mean.copy_(torch.tensor(mean, dtype=torch.float32))
        model.input_std.copy_(torch.tensor(std, dtype=torch.float32))
        model.output_scale.copy_(torch.tensor(scale, dtype=torch.float32))
        model.output_offset.copy_(torch.tensor(off, dtype=torch.float32))
        xt = torch.tensor(Xa, dtype=torch.float32)
        tt = torch.tensor(Yt / scale, dtype=torch.float32)
        opt_cls = {"adam": torch.optim.Adam, "nadam": torch.optim.NAdam}[optimizer]
        opt = opt_cls(model.parameters(), lr=lr, weight_decay=weight_decay)
        gen = torch.Generator().manual_seed(int(seed))
        tr = torch.tensor(train_idx)
        va = torch.tensor(val_idx)
        best = (float("inf"), 0, {k: v.clone() for k, v in model.state_dict().items()})
        hist: list[tuple[int, float, float]] = []
        for ep in range(int(epochs)):
            model.train()
            order = tr[torch.randperm(tr.numel(), generator=gen)]
            tot = 0.0
            for b in range(0, order.numel(), int(batch_size)):
                ib = order[b:b + int(batch_size)]
                opt.zero_grad()
                loss = torch.mean((model.scaled(xt[ib]) - tt[ib]) ** 2)
                loss.backward()
                opt.step()
                tot += float(loss.detach()) * ib.numel()
            model.eval()
            with torch.no_grad():
                vl = float(torch.mean((model.scaled(xt[va]) - tt[va]) ** 2))
            hist.append((ep, tot / tr.numel(), vl))
            if vl < best[0]:
                best = (vl, ep, {k: v.clone() for k, v in model.state_dict().items()})
            elif ep - best[1] >= int(patience):
                break
        model.load_state_dict(best[2])
        model.eval()
        with torch.no_grad():
            pred = model(torch.tensor(Xa, dtype=torch.float32)).double().numpy()
    if n_test:
        err = pred[test_idx] - Ya[test_idx]
        if mse_norm is None:
            norm = Ya[train_idx].max(axis=0) - Ya[train_idx].min(axis=0)
        else:
            norm = np.asarray(mse_norm, dtype=np.float64)
        norm = np.where(norm > 1e-12, norm, 1.0)
        mse = np.mean(err ** 2, axis=0)
        mse_s = np.mean((err / norm) ** 2, axis=0)
    else:
        mse = mse_s = np.full(n_out, np.nan)
    return TrainResult(model, train_idx, val_idx, test_idx, mse, mse_s, hist, best[1])


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder + ``os.replace``."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent or ".")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@dataclass
class MLPWeights:
    """The plain weights of f_θ (numpy only) and their float64 reference evaluation.

    Attributes
    ----------
    W, b : lists of (out, in) / (out,) float32 arrays, one per layer.
    input_mean, input_std, output_scale, output_offset : float32 vectors.
    input_names, output_names : names, in order.
    domain_lo, domain_hi : (n_in,) float64 declared operating box.
    meta : dict, provenance.
    """

    W: list[NDArray[np.float32]]
    b: list[NDArray[np.float32]]
    input_mean: NDArray[np.float32]
    input_std: NDArray[np.float32]
    output_scale: NDArray[np.float32]
    output_offset: NDArray[np.float32]
    input_names: list[str]
    output_names: list[str]
    domain_lo: FloatArray
    domain_hi: FloatArray
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n_in(self) -> int:
        return int(self.W[0].shape[1])

    @property
    def n_out(self) -> int:
        return int(self.W[-1].shape[0])

    @classmethod
    def from_module(cls, model: FThetaMLP, input_names: Sequence[str],
                    output_names: Sequence[str], domain_lo: ArrayLike, domain_hi: ArrayLike,
                    meta: dict[str, Any] | None = None) -> MLPWeights:
        """Extract the weights of a trained :class:`FThetaMLP`."""
        def f32(t: torch.Tensor) -> NDArray[np.float32]:
            return t.detach().cpu().numpy().astype(np.float32).copy()

        w = cls([f32(layer.weight) for layer in model.layers],
                [f32(layer.bias) for layer in model.layers],
                f32(model.input_mean), f32(model.input_std), f32(model.output_scale),
                f32(model.output_offset), list(input_names), list(output_names),
                np.asarray(domain_lo, dtype=np.float64).copy(),
                np.asarray(domain_hi, dtype=np.float64).copy(), dict(meta or {}))
        w.check("module")
        return w

    def check(self, where: str) -> None:
        """Check the contract's shapes and values; :class:`ModelFileError` naming ``where``."""
        L = len(self.W)
        if L < 1 or len(self.b) != L:
            raise ModelFileError(f"{where}: need n_layers >= 1 and as many b as W")
        for i in range(L):
            if self.W[i].ndim != 2 or self.b[i].shape != (self.W[i].shape[0],):
                raise ModelFileError(f"{where}: W{i} {self.W[i].shape} / b{i} "
                                     f"{self.b[i].shape} are not (out, in) / (out,)")
            if i and self.W[i].shape[1] != self.W[i - 1].shape[0]:
                raise ModelFileError(f"{where}: W{i} takes {self.W[i].shape[1]} inputs but "
                                     f"layer {i - 1} gives {self.W[i - 1].shape[0]}")
            if not (np.all(np.isfinite(self.W[i])) and np.all(np.isfinite(self.b[i]))):
                raise ModelFileError(f"{where}: W{i} or b{i} is not finite")
        n_in, n_out = self.n_in, self.n_out
        for name, n in (("input_mean", n_in), ("input_std", n_in), ("output_scale", n_out),
                        ("output_offset", n_out), ("domain_lo", n_in), ("domain_hi", n_in)):
            a = getattr(self, name)
            if a.shape != (n,) or not np.all(np.isfinite(a)):
                raise ModelFileError(f"{where}: {name} has shape {a.shape}, expected ({n},) "
                                     f"finite")
        if np.any(self.input_std <= 0):
            raise ModelFileError(f"{where}: input_std must be > 0")
        if np.any(self.output_scale <= 0):
            raise ModelFileError(f"{where}: output_scale must be > 0")
        if np.any(self.domain_lo > self.domain_hi):
            raise ModelFileError(f"{where}: domain_lo > domain_hi")
        if len(self.input_names) != n_in or len(self.output_names) != n_out:
            raise ModelFileError(f"{where}: {len(self.input_names)} input names / "
                                 f"{len(self.output_names)} output names for a {n_in} -> "
                                 f"{n_out} network")

    def predict(self, x: ArrayLike) -> FloatArray:
        """Reference evaluation in float64 (weights upcast exactly); ``x`` (n_in,) or (n, n_in)."""
        xa = np.asarray(x, dtype=np.float64)
        single = xa.ndim == 1
        xa = np.atleast_2d(xa)
        if xa.shape[1] != self.n_in:
            raise ModelFileError(f"input has {xa.shape[1]} features; the network takes "
                                 f"{self.n_in}")
        z = (xa - self.input_mean.astype(np.float64)) / self.input_std.astype(np.float64)
        for i in range(len(self.W)):
            z = z @ self.W[i].astype(np.float64).T + self.b[i].astype(np.float64)
            z = np.maximum(z, 0.0)
        y = self.output_offset.astype(np.float64) + self.output_scale.astype(np.float64) * z
        return y[0] if single else y


def npz_bytes(arrays: dict[str, Any]) -> bytes:
    """An uncompressed ``.npz`` of ``arrays`` with fixed zip timestamps (same arrays, same
    bytes; :func:`numpy.savez` stamps the current time)."""
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as zf:
        for name, val in arrays.items():
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(val), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o644 << 16
            zf.writestr(info, member.getvalue())
    return buf.getvalue()


def save_npz(w: MLPWeights, path: str | Path) -> None:
    """Write the plain weights file (the contract above) atomically."""
    w.check(str(path))
    arrs: dict[str, Any] = {"format": np.array(FORMAT), "n_layers": np.array(len(w.W))}
    for i, (Wi, bi) in enumerate(zip(w.W, w.b, strict=True)):
        arrs[f"W{i}"] = Wi.astype(np.float32)
        arrs[f"b{i}"] = bi.astype(np.float32)
    arrs.update(input_mean=w.input_mean.astype(np.float32),
                input_std=w.input_std.astype(np.float32),
                output_scale=w.output_scale.astype(np.float32),
                output_offset=w.output_offset.astype(np.float32),
                input_names=np.array(w.input_names), output_names=np.array(w.output_names),
                domain_lo=w.domain_lo.astype(np.float64), domain_hi=w.domain_hi.astype(np.float64),
                meta_json=np.array(json.dumps(w.meta, sort_keys=True)))
    atomic_write_bytes(path, npz_bytes(arrs))


def load_npz(path: str | Path) -> MLPWeights:
    """Read and check a plain weights file; :class:`ModelFileError` names the file and field."""
    p = Path(path)
    try:
        z = np.load(p, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise ModelFileError(f"{p}: not a readable .npz file ({exc})") from None
    try:
        with z:
            def get(name: str) -> NDArray[Any]:
                if name not in z.files:
                    raise ModelFileError(f"{p}: missing field {name!r}")
                return z[name]

            fmt = str(get("format"))
            if fmt != FORMAT:
                raise ModelFileError(f"{p}: format {fmt!r}, expected {FORMAT!r}")
            L = int(get("n_layers"))
            W = [get(f"W{i}").astype(np.float32) for i in range(L)]
            b = [get(f"b{i}").astype(np.float32) for i in range(L)]
            try:
                meta = json.loads(str(get("meta_json")))
            except json.JSONDecodeError as exc:
                raise ModelFileError(f"{p}: meta_json is not JSON ({exc})") from None
            w = MLPWeights(W, b, get("input_mean").astype(np.float32),
                           get("input_std").astype(np.float32),
                           get("output_scale").astype(np.float32),
                           get("output_offset").astype(np.float32),
                           [str(s) for s in get("input_names")],
                           [str(s) for s in get("output_names")],
                           get("domain_lo").astype(np.float64),
                           get("domain_hi").astype(np.float64), meta)
    except (ValueError, EOFError, OSError, KeyError, zipfile.BadZipFile) as exc:
        if isinstance(exc, ModelFileError):
            raise
        raise ModelFileError(f"{p}: corrupted ({exc})") from None
    w.check(str(p))
    return w


def save_onnx(w: MLPWeights, path: str | Path, opset: int = 17) -> None:
    """Write the contract's ONNX graph (Sub, Div, Gemm/Relu..., Mul, Add) atomically."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    w.check(str(path))
    inits = [numpy_helper.from_array(w.input_mean.astype(np.float32), "input_mean"),
             numpy_helper.from_array(w.input_std.astype(np.float32), "input_std"),
             numpy_helper.from_array(w.output_scale.astype(np.float32), "output_scale"),
             numpy_helper.from_array(w.output_offset.astype(np.float32), "output_offset")]
    nodes = [helper.make_node("Sub", ["x", "input_mean"], ["centred"]),
             helper.make_node("Div", ["centred", "input_std"], ["z0"])]
    prev = "z0"
    L = len(w.W)
    for i in range(L):
        inits += [numpy_helper.from_array(w.W[i].astype(np.float32), f"W{i}"),
                  numpy_helper.from_array(w.b[i].astype(np.float32), f"b{i}")]
        nodes.append(helper.make_node("Gemm", [prev, f"W{i}", f"b{i}"], [f"g{i}"], transB=1))
        nodes.append(helper.make_node("Relu", [f"g{i}"], [f"z{i + 1}"]))
        prev = f"z{i + 1}"
    nodes += [helper.make_node("Mul", [prev, "output_scale"], ["scaled"]),
              helper.make_node("Add", ["scaled", "output_offset"], ["y"])]
    graph = helper.make_graph(
        nodes, "f_theta", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, w.n_in])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, w.n_out])], inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)],
                              producer_name="tafsm plants.learning")
    model.ir_version = 8
    for k, v in (("input_names", ",".join(w.input_names)),
                 ("output_names", ",".join(w.output_names)),
                 ("meta_json", json.dumps(w.meta, sort_keys=True))):
        e = model.metadata_props.add()
        e.key, e.value = k, v
    onnx.checker.check_model(model)
    atomic_write_bytes(path, model.SerializeToString())
