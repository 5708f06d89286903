"""The Z3 verification engine: bounded model checking, unbounded proofs with re-checked
certificates, and parameter synthesis.

>>> from tafsm.missions import get_model
>>> from verification import smt
>>> r = smt.check(get_model("vtxo"), "A[] (Mission.Transient imply Mission.t2 <= u2)")
>>> r.status, r.holds, r.certificate["recheck"]["ok"]
('PROVED', True, True)

See ``docs/smt.md`` for the encoding, the engines, the statuses and the certificate format.
"""

from .engine import (
    DEFAULT_DEPTH,
    DEFAULT_RLIMIT,
    DEFAULT_TIME_LIMIT,
    ENGINES,
    SMTUsageError,
    check,
    check_all,
    to_smtlib,
)
from .synth import SynthResult, synth

__all__ = [
           "DEFAULT_DEPTH",
           "DEFAULT_RLIMIT",
           "DEFAULT_TIME_LIMIT",
           "ENGINES",
           "SMTUsageError",
           "SynthResult",
           "check",
           "check_all",
           "synth",
           "to_smtlib",
]
