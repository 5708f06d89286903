"""Shared test configuration: hypothesis profiles.

``ci`` (default) keeps the suite fast; ``thorough`` (``HYPOTHESIS_PROFILE=thorough``) runs
thousands of examples for the differential and property tests.
"""

import os

from hypothesis import HealthCheck, settings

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
    import pytest

    skip = pytest.mark.skip(reason="slow: set TAFSM_SLOW_TESTS=1 to run")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
