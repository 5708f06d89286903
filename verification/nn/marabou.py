"""Optional cross-check with Marabou (``maraboupy``, a PyPI extra; not a dependency).

:func:`marabou_check` hands the same ONNX network and VNN-LIB property to Marabou and maps
its answer to our statuses (``sat`` -> VIOLATED, ``unsat`` -> PROVED, else UNKNOWN).
:func:`available` tells whether ``maraboupy`` can be imported; the tests skip with that
reason when it cannot.
"""

from __future__ import annotations

from typing import Any

__all__ = ["available", "marabou_check"]


def available() -> tuple[bool, str]:
    """``(True, "")`` if ``maraboupy`` imports, else ``(False, why)``."""
    try:
        import maraboupy  # type: ignore[import-not-found]  # noqa: F401
    except ImportError as exc:
        return False, f"maraboupy is not installed ({exc}); pip install maraboupy"
    return True, ""


def marabou_check(onnx_path: str, vnnlib_path: str, timeout: int = 60) -> dict[str, Any]:
    """Run Marabou on ``onnx_path`` / ``vnnlib_path``; ``{"status", "raw"}``.

    Raises
    ------
    RuntimeError
        If ``maraboupy`` is not installed.
    """
    ok, why = available()
    if not ok:
        raise RuntimeError(why)
    from maraboupy import Marabou

    net = Marabou.read_onnx(onnx_path)
    opts = Marabou.createOptions(timeoutInSeconds=timeout, verbosity=0)
    res = net.solve(propertyFilename=vnnlib_path, options=opts)
    raw = res[0] if isinstance(res, tuple) else res
    status = {"sat": "VIOLATED", "unsat": "PROVED"}.get(str(raw).lower(), "UNKNOWN")
    return {"status": status, "raw": str(raw)}
