"""Shared fixtures: one full audit of the built-in ``vtxo`` per test session (in process, one
worker), reused read-only by the determinism, check, diff and report tests."""

from __future__ import annotations

import shutil

import pytest


@pytest.fixture(scope="session")
def vtxo_audit(tmp_path_factory: pytest.TempPathFactory) -> str:
    from verification.audit.build import build_audit

    out = str(tmp_path_factory.mktemp("audit") / "vtxo-1")
    build_audit("vtxo", out, workers=1)
    return out


@pytest.fixture()
def audit_copy(vtxo_audit: str, tmp_path) -> str:  # type: ignore[no-untyped-def]
    """A private copy of the session's audit folder (to tamper with)."""
    dst = str(tmp_path / "copy")
    shutil.copytree(vtxo_audit, dst)
    return dst
