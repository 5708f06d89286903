"""The ``tafsm nn`` commands: ``check`` (a VNN-LIB property on an ONNX / .npz network) and
``certify`` (f_θ against the supervisor's synthesised u2 interval).  See docs/nn.md.

Exit codes: ``check``: 0 PROVED, 1 VIOLATED or UNKNOWN (not established), 2 input error.
``certify``: 0 the whole domain proved, 1 a counterexample or a part of the domain not
proved, 2 input error.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from typing import Any

from .. import __version__
from ._common import EXIT_FAIL, EXIT_OK, UsageError, load_model, print_json


def _sha(path: str) -> str:
    try:
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()
    except OSError as exc:
        raise UsageError(f"{path}: cannot read: {exc}") from None


def cmd_check(a: argparse.Namespace) -> int:
    from verification.nn import Options, check, load_network, read_vnnlib

    if a.time_limit is not None and a.time_limit <= 0:
        raise UsageError("--time-limit must be positive")
    if a.max_nodes < 1:
        raise UsageError("--max-nodes must be at least 1")
    net = load_network(a.net)
    prop = read_vnnlib(a.prop)
    opts = Options(max_nodes=a.max_nodes, time_limit=a.time_limit or 60.0,
                   trust_milp=a.trust_milp, seed=a.seed)
    r = check(net, prop, opts)
    doc = r.to_json()
    res = {"query": a.prop, "requirement": None, "status": r.status, "engine": "nn-bab",
           "options": opts.to_json(), **{k: doc[k] for k in ("bounds", "counterexample",
                                                             "replayed", "cases", "stats",
                                                             "reason")}}
    out = {"model": a.net, "model_sha256": _sha(a.net), "network_sha256": net.digest(),
           "property_sha256": _sha(a.prop), "tafsm_version": __version__, "results": [res]}
    if a.json:
        print_json(out)
    else:
        b = doc["bounds"]
        print(f"{a.prop}: {r.status}  (bound on max min_i g_i: [{b['lower']}, {b['upper']}]; "
              f"{r.stats['nodes']} nodes, {r.stats['seconds']} s)")
        if r.counterexample is not None:
            print(f"  counterexample x = {r.counterexample.x}")
            print(f"  network output y = {r.counterexample.y}")
        if r.reason:
            print(f"  reason: {r.reason}")
    return EXIT_OK if r.status == "PROVED" else EXIT_FAIL


def _read_domain(path: str, n: int) -> Any:
    import numpy as np

    try:
        with open(path, encoding="utf-8") as fh:
            d = json.load(fh)
    except (OSError, ValueError) as exc:
        raise UsageError(f"{path}: cannot read the domain JSON: {exc}") from None
    try:
        lo, hi = np.array(d["lo"], dtype=float), np.array(d["hi"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise UsageError(f"{path}: expected {{\"lo\": [...], \"hi\": [...]}}") from None
    if lo.shape != (n,) or hi.shape != (n,):
        raise UsageError(f"{path}: lo and hi must have {n} entries (the network's inputs)")
    return lo, hi


def cmd_certify(a: argparse.Namespace) -> int:
    import numpy as np

    from verification.nn import Options, load_network
    from verification.nn.certify import certify, u2_interval

    net = load_network(a.net)
    model = load_model(a.model)
    if a.domain:
        dom = _read_domain(a.domain, net.n_in)
    elif net.domain is not None:
        dom = net.domain
    else:
        raise UsageError(f"{a.net}: no declared domain in the file; give --domain FILE.json")
    if a.u2:
        lo_s, sep, hi_s = a.u2.partition(":")
        try:
            u2 = (int(lo_s), int(hi_s))
        except ValueError:
            raise UsageError(f"--u2 takes LO:HI integers, got {a.u2!r}") from None
        if not sep or u2[0] > u2[1]:
            raise UsageError(f"--u2 takes LO:HI with LO <= HI, got {a.u2!r}")
        synth_info: dict[str, Any] = {"interval": list(u2), "source": "--u2 (not synthesised)"}
    else:
        synth_info = u2_interval(model)
        u2 = (int(synth_info["interval"][0]), int(synth_info["interval"][1]))
    if a.max_boxes < 1:
        raise UsageError("--max-boxes must be at least 1")
    opts = Options(max_nodes=a.max_nodes, time_limit=30.0, samples=64, seed=a.seed)
    res = certify(net, u2, (np.asarray(dom[0]), np.asarray(dom[1])), a.out,
                  max_boxes=a.max_boxes, box_opts=opts, time_limit=a.time_limit,
                  extra={"model": model.name, "model_sha256": model.sha256(),
                         "net_file": a.net, "net_file_sha256": _sha(a.net),
                         "tafsm_version": __version__, "u2_synthesis": synth_info})
    if a.json:
        print_json(res.doc)
    else:
        print(f"{a.net} against {model.name}: u2 in [{u2[0]}, {u2[1]}] -> "
              f"{u2[0] - 1} < T <= {u2[1]}, 0.01 < k1, k2 < 3")
        print(f"  {res.status}: {res.fraction_proved:.6f} of the domain volume proved "
              f"({len(res.boxes)} proved boxes of {res.doc['boxes_examined']} examined)")
        for nm, c in sorted(res.doc["counterexamples"].items()):
            print(f"  {nm} violated at x = {c['x']} (y = {c['y']})")
        print(f"  wrote {a.out}/certificate.json and {a.out}/props/*.vnnlib")
    return EXIT_OK if res.status == "PROVED" else EXIT_FAIL


def register(sub: Any) -> None:
    p = sub.add_parser("nn", help="ReLU-network verification (f_θ): check, certify")
    nsub = p.add_subparsers(dest="nn_command", required=True)
    s = nsub.add_parser("check", help="decide a VNN-LIB property on an ONNX / .npz network")
    s.add_argument("net", metavar="NET.onnx|NET.npz")
    s.add_argument("prop", metavar="PROP.vnnlib")
    s.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                   help="wall-clock guard (default 60 s); UNKNOWN when reached")
    s.add_argument("--max-nodes", type=int, default=5000,
                   help="branch-and-bound nodes per case (the deterministic budget)")
    s.add_argument("--trust-milp", action="store_true",
                   help="close leaves on the MILP's (HiGHS, tolerance-based) verdict")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_check)
    s = nsub.add_parser("certify", help="prove f_θ's T and gains inside the verified region")
    s.add_argument("model", help="the mission model (for the u2 synthesis), e.g. vtxo")
    s.add_argument("--net", required=True, metavar="F.npz|F.onnx")
    s.add_argument("--domain", metavar="FILE.json",
                   help='{"lo": [...], "hi": [...]} (default: the domain in the .npz)')
    s.add_argument("--u2", metavar="LO:HI", help="skip the synthesis, use this u2 interval")
    s.add_argument("--out", required=True, metavar="DIR")
    s.add_argument("--max-boxes", type=int, default=256)
    s.add_argument("--max-nodes", type=int, default=20, help="B&B nodes per box and property")
    s.add_argument("--time-limit", type=float, default=600.0, metavar="SECONDS")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_certify)
