"""Search algorithms written once, as free functions over the transition-system protocol.

Every algorithm here works on any object with ``initial_states()`` and ``successors(state)``
(the protocol :class:`tafsm.semantics.TransitionSystem`): the zone graph of
:mod:`verification.zg`, the integer-time semantics of :mod:`verification.oracle`, the untimed
abstraction used by :mod:`verification.smt.induction`.  What differs between them -- how a
state is stored and when a new state is *covered* by a stored one -- is a store object
(:class:`Store`), as in TChecker's ``algorithms/`` over ``ts/`` and ``graph/``.

* :func:`reach` -- reachability (BFS or DFS) with a passed/waiting list and an acceptance
  test; also a full exploration (``stop=False``);
* :func:`tarjan` -- strongly connected components (iterative Tarjan), once;
* :func:`unblocked_sccs` -- the SCC decomposition of liveness checking: components pruned
  until every *bounded* label met inside is *released* inside (for timed automata: every
  clock bounded above is reset), as in Herbreteau, Srivathsan and Walukiewicz's
  non-Zenoness construction;
* :func:`cycle_through` -- a cycle inside a component through a list of required edges.
"""

from __future__ import annotations

from .liveness import cycle_through, unblocked_sccs
from .reach import ExactStore, Store, reach
from .scc import nontrivial, tarjan

__all__ = ["ExactStore", "Store", "cycle_through", "nontrivial", "reach", "tarjan",
           "unblocked_sccs"]
