"""The zone checker against brute force on random closed networks.

Theorem used (digitization; Henzinger, Manna and Pnueli, "What good are digital clocks?",
ICALP 1992): for a timed automaton whose guards and invariants are all *closed* (only
``<=``, ``>=``, ``==``; no diagonal constraints), the discrete states reachable with
real-valued delays are exactly those reachable with integer delays.  With clock values capped
at the largest constant + 1 (values above it satisfy the same constraints), integer-time
exploration (:mod:`verification.oracle`) is finite and knows nothing about zones or
extrapolation; for every location of every process, ``E<> P.loc`` from the zone checker must
agree with it, under every abstraction and both search orders, and every witness trace replays
(the checker replays it before answering; here we replay it again).

Networks come from :func:`tafsm.strategies.networks` (1-3 processes, 1-2 clocks, constants
<= 3, closed constraints, urgent/committed locations, binary/broadcast/urgent/input channels,
bounded integers, parameters at a drawn valuation).  Example counts come from the hypothesis
profile in ``tests/conftest.py`` (``ci`` by default, ``HYPOTHESIS_PROFILE=thorough`` for
thousands).
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tafsm.runtime import replay
from tafsm.strategies import networks, parameter_valuations
from verification import oracle, zones
from verification.evidence import PROVED, VIOLATED

#: A few hundred examples in the default (``ci``) profile, the profile's count when larger.
MANY = max(250, settings.default.max_examples)


@st.composite
def closed_problems(draw):
    net = draw(networks(processes=(1, 3), clocks=(1, 2), locations=(2, 4), edges=(1, 5),
                        max_constant=3, closed_only=True, diagonal=False))
    params = draw(parameter_valuations(net))
    return net, params


def _locations(net):
    for p in net.processes:
        for loc in net.template(p.template).locations:
            yield p.name, loc.name


@settings(max_examples=MANY, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(closed_problems(), st.sampled_from(["lu", "extra-lu", "m", "global"]),
       st.sampled_from(["bfs", "dfs"]))
def test_location_reachability_matches_integer_time_oracle(problem, extrapolation, search):
    net, params = problem
    truth = oracle.reachable_locations(net, params, max_states=200_000)
    for pname, loc in _locations(net):
        r = zones.check(net, f"E<> {pname}.{loc}", params, extrapolation=extrapolation,
                        search=search, max_states=50_000)
        assert r.status in (PROVED, VIOLATED), (r.status, r.reason)
        assert r.holds == ((pname, loc) in truth), (pname, loc, extrapolation, str(net))
        if r.holds:
            assert r.replayed and replay(net, params, r.trace).ok
            assert r.trace is not None


@settings(max_examples=max(150, settings.default.max_examples), deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(closed_problems())
def test_discrete_state_reachability_matches_oracle(problem):
    """Reachable (locations, integers) vectors: the zone graph's discrete states (LU, full
    exploration with ``sup``) equal the oracle's."""
    net, params = problem
    truth = oracle.reachable_discrete(net, params, max_states=200_000)
    from verification.zones import _Checker

    ck = _Checker(net, params, "bfs", 50_000, None, "lu")
    eng = ck.engine([], 0, False)
    ck.reach(eng, None, lambda n: None, stop=False)
    found = {d for (d, _mode) in eng.passed}
    # covered states are removed from the passed list, but their discrete state stays
    assert found == truth
