"""ReLU-network verification: sound and complete bounds for the f_θ predictor (docs/nn.md).

Reads plain weights (``.npz``, the f_θ contract) and ONNX; VNN-LIB properties; interval,
linear-relaxation (CROWN / DeepPoly back-substitution) and complete (branch-and-bound with
LP bounds and an exact MILP per leaf) verification; certification of f_θ against the
supervisor's synthesised u2 interval; a runtime envelope monitor.  Never imports torch.
"""

from .bab import CheckResult, Options, check, check_case, output_bounds
from .network import Layer, NNError, ReluNetwork, load_network, load_npz, save_npz
from .vnnlib import Case, LinCon, Property, parse_vnnlib, read_vnnlib, write_vnnlib

__all__ = [
           "Case",
           "CheckResult",
           "Layer",
           "LinCon",
           "NNError",
           "Options",
           "Property",
           "ReluNetwork",
           "check",
           "check_case",
           "load_network",
           "load_npz",
           "output_bounds",
           "parse_vnnlib",
           "read_vnnlib",
           "save_npz",
           "write_vnnlib",
]
