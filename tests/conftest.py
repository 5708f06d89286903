"""Shared test configuration: hypothesis profiles and the small networks several test files
build (one source for each).

``ci`` (default) keeps the suite fast; ``thorough`` (``HYPOTHESIS_PROFILE=thorough``) runs
thousands of examples for the differential and property tests.

The shared networks are pytest fixtures (``tests`` is not a package and pytest runs with
``--import-mode=importlib``, so test files cannot import a helper module reliably): a fixture
named ``*_net`` returns a built network, one named ``make_*`` a function that builds one.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import HealthCheck, settings

from tafsm.dsl import NetworkBuilder
from tafsm.expr import And
from tafsm.ir import Network

settings.register_profile(
    "ci", max_examples=60, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "thorough", max_examples=3000, deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_configure(config):  # type: ignore[no-untyped-def]
    config.addinivalue_line(
        "markers", "slow: heavy case, run only with TAFSM_SLOW_TESTS=1 (full sizes live in bench/)")


def pytest_collection_modifyitems(config, items):  # type: ignore[no-untyped-def]
    if os.environ.get("TAFSM_SLOW_TESTS") == "1":
        return
    skip = pytest.mark.skip(reason="slow: set TAFSM_SLOW_TESTS=1 to run")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


# ---- shared small networks ---------------------------------------------------------------


def one_process(build_template: Callable[[NetworkBuilder, Any], None], name: str = "m") -> Network:
    """A network ``name`` of one template ``T`` (filled in by ``build_template(net, t)``)
    instantiated once as process ``P``."""
    net = NetworkBuilder(name)
    t = net.template("T")
    build_template(net, t)
    net.process("P", t)
    return net.build()


def timer(limit: int = 40, bad_hi: int | None = None, lo: int = 1, hi: int = 100,
          name: str = "timer") -> Network:
    """``P`` stays in ``A`` exactly ``T`` time units (parameter ``T`` in ``[lo, hi]``,
    invariant ``x <= T``, guard ``x >= T`` to ``Done``); ``Bad`` needs ``x > limit`` while in
    ``A`` and, with ``bad_hi``, ``T <= bad_hi``.  So ``A[] !P.Bad`` holds iff ``T <= limit``
    (or ``T > bad_hi``)."""
    net = NetworkBuilder(name)
    T = net.parameter("T", lo, hi, default=10)
    t = net.template("Tm")
    x = t.clock("x")
    t.location("A", invariant=x <= T, initial=True)
    t.location("Done")
    t.location("Bad")
    t.edge("A", "Done", guard=x >= T, reset=[x], name="done")
    guard = x > limit if bad_hi is None else And(x > limit, T <= bad_hi)
    t.edge("A", "Bad", guard=guard, name="bad")
    net.process("P", t)
    return net.build()


def _bad_initial(net: NetworkBuilder, t: Any) -> None:
    x = t.clock("x")
    t.location("L0", initial=True, invariant=x < 0)


@pytest.fixture
def make_one_process() -> Callable[..., Network]:
    """:func:`one_process`."""
    return one_process


@pytest.fixture
def make_timer() -> Callable[..., Network]:
    """:func:`timer`: the parametric timer of the SMT and synthesis tests."""
    return timer


@pytest.fixture
def bad_initial_net() -> Network:
    """One location ``P.L0`` whose invariant ``x < 0`` no initial state satisfies."""
    return one_process(_bad_initial, "bad")
