"""The zone graph along TChecker's lines (``include/tchecker/zg/``).

* :mod:`~verification.zg.bounds` -- clock bounds: the static LU analysis, per location vector;
* :mod:`~verification.zg.extrapolation` -- abstractions as strategy objects;
* :mod:`~verification.zg.semantics` -- the zone semantics, implementing the transition-system
  protocol of :mod:`tafsm.semantics` (initial states; successors, each with the step taken);
* :mod:`~verification.zg.passed` -- passed lists (subsumption, the liveness graph);
* :mod:`~verification.zg.trace` -- trace concretisation (exact, small delays) and replay;
* :mod:`~verification.zg.checker` -- the query kinds, searched with
  :mod:`verification.algorithms`.

:mod:`verification.zones` is the public façade (``check``, ``check_all``).
"""

from __future__ import annotations

from .bounds import ClockBounds, lu_bounds
from .extrapolation import EXTRAPOLATIONS, Extrapolation
from .semantics import Node, Step, ZoneGraph
from .trace import ConcretisationError

__all__ = ["EXTRAPOLATIONS", "ClockBounds", "ConcretisationError", "Extrapolation", "Node",
           "Step", "ZoneGraph", "lu_bounds"]
