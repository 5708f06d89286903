"""The ``tafsm`` command: the one composition root, which may import every package.

Each command group lives in a module of this package with a ``register(sub)`` function that
adds its sub-parsers (each sets ``fn``, the function run with the parsed arguments).  Exit
codes everywhere: 0 as expected, 1 a property failed or there are findings, 2 a usage or model
error.  ``--json`` prints the evidence objects (see ARCHITECTURE.md).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import ModelError, SupervisorError, TafsmError
from ._common import EXIT_FAIL, EXIT_OK, EXIT_USAGE, UsageError

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_FAIL", "EXIT_USAGE", "UsageError"]

#: The modules of this package that contribute sub-commands, in help order.
COMMAND_MODULES: tuple[str, ...] = (
    "core",
    "nn",
)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="tafsm",
        description="Verified timed-automaton supervisors. MODEL is a built-in name "
        "(vtxo, vtxo-paper), an UPPAAL .xml file, or a Python file defining a network.",
    )
    p.add_argument("--version", action="version", version=f"tafsm {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return int(exc.code or 0)
    try:
        return int(a.fn(a))
    except (UsageError, ModelError) as exc:
        print(f"tafsm: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except SupervisorError as exc:
        print(f"tafsm: supervisor error: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except TafsmError as exc:
        print(f"tafsm: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
