"""What every ``tafsm`` sub-command shares: exit codes, the usage error, argument helpers.

Exit codes everywhere: 0 as expected, 1 a property failed or there are findings, 2 a usage or
model error.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from typing import Any

from ..errors import TafsmError
from ..ir import Network

__all__ = ["EXIT_OK", "EXIT_FAIL", "EXIT_USAGE", "UsageError", "parse_params", "load_model",
           "print_json", "write_text"]

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2


class UsageError(TafsmError):
    """A command line that cannot be carried out as given (exit code 2)."""


def parse_params(items: Sequence[str] | None) -> dict[str, int]:
    """``["u2=48", ...]`` as a dict; a malformed item is a :class:`UsageError`."""
    out: dict[str, int] = {}
    for it in items or ():
        name, sep, val = it.partition("=")
        if not sep or not name:
            raise UsageError(f"--param takes name=value, got {it!r}")
        try:
            out[name.strip()] = int(val)
        except ValueError:
            raise UsageError(f"--param {name}: {val!r} is not an integer") from None
    return out


def load_model(spec: str) -> Network:
    """A MODEL argument: a built-in name, an UPPAAL ``.xml`` file or a Python file."""
    from ..loader import load_model as _load_model

    return _load_model(spec)


def print_json(obj: Any) -> None:
    print(json.dumps(obj, indent=2, sort_keys=True))


def write_text(text: str, path: str | None) -> None:
    """Write ``text`` to ``path``, or to standard output for ``None`` / ``"-"``."""
    if path in (None, "-"):
        sys.stdout.write(text)
    else:
        with open(path, "w", encoding="utf-8") as fh:  # type: ignore[arg-type]
            fh.write(text)
