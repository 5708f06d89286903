"""Differential test: the SMT engine and the zone checker agree on reachability.

Random small networks (:func:`tafsm.strategies.networks`: urgent and committed locations,
binary, broadcast, urgent and input channels, diagonal guards, parameters, bounded integers)
with every parameter fixed to a drawn valuation; the target is a location of one process,
``deadlock``, a location in deadlock, or a location together with a value of an integer.

Both answers must be conclusive-and-equal or at least one inconclusive; a witness of either
engine has been replayed on the supervisor, a proof of the SMT engine re-checked by
:mod:`verification.certificates`.  When the zone checker finds a witness of ``L`` steps the SMT
engine must find one too (BMC searches at least ``L`` steps).

The number of examples comes from the hypothesis profile (``tests/conftest.py``): ``ci``
(default) or ``thorough`` (``HYPOTHESIS_PROFILE=thorough python -m pytest
tests/verification/test_differential_smt_zones.py``).
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tafsm.expr import And, Ref
from tafsm.runtime import replay
from tafsm.strategies import networks, parameter_valuations
from verification import smt, zones
from verification.evidence import PROVED, VIOLATED
from verification.queries import Deadlock, LocAtom, Reach


@st.composite
def reachability_problems(draw):
    net = draw(networks(processes=(1, 3), clocks=(1, 2), locations=(2, 4), edges=(1, 6)))
    params = draw(parameter_valuations(net))
    p = draw(st.sampled_from(net.processes))
    loc = draw(st.sampled_from([lc.name for lc in net.template(p.template).locations]))
    kind = draw(st.sampled_from(["loc", "loc", "deadlock", "loc-deadlock", "loc-data"]))
    if kind == "loc":
        f = LocAtom(p.name, loc)
    elif kind == "deadlock":
        f = Deadlock()
    elif kind == "loc-deadlock":
        f = And(LocAtom(p.name, loc), Deadlock())
    elif net.ints:
        d = net.ints[0]
        f = And(LocAtom(p.name, loc), Ref(d.name, "int") == draw(st.integers(d.lo, d.hi)))
    else:
        f = LocAtom(p.name, loc)
    return net, params, Reach(f)


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(reachability_problems())
def test_smt_and_zones_agree_on_reachability(problem):
    net, params, q = problem
    # deterministic budgets only (states, Z3 resource units); the wall clock is a loose guard,
    # so a conclusive assertion cannot flip on a loaded machine
    a = zones.check(net, q, params, max_states=20000)
    steps = len([s for s in a.trace if s.edges]) if a.trace else 0
    b = smt.check(net, q, params, rlimit=20_000_000, time_limit=600, depth=max(steps, 12))
    if a.status in (PROVED, VIOLATED) and b.status in (PROVED, VIOLATED):
        assert a.holds == b.holds, (str(q), params, a.status, b.status, str(net))
    if a.status == PROVED:  # a replayed witness of <= depth steps: BMC must find one
        assert b.status == PROVED, (str(q), params, b.status, b.reason, str(net))
    if b.trace is not None:
        assert b.replayed and replay(net, params, b.trace).ok
    if b.certificate is not None:
        assert b.certificate["recheck"]["ok"]
