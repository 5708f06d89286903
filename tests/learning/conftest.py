"""Fixtures of the learning tests: one trained example network per session."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("torch")


@pytest.fixture(scope="session")
def example_model(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    from plants.learning.examples import train_example

    return train_example(Path(tmp_path_factory.mktemp("example")), seed=0)
