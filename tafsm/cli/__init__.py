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
from ..errors import InternalError, ModelError, SemanticsError, SupervisorError, TafsmError
from ._common import (
    EXIT_FAIL,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_PIPE,
    EXIT_USAGE,
    Budget,
    UsageError,
)

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_FAIL", "EXIT_USAGE", "EXIT_INTERNAL",
           "EXIT_INTERRUPTED", "EXIT_PIPE", "UsageError"]

#: The modules of this package that contribute sub-commands, in help order.
COMMAND_MODULES: tuple[str, ...] = (
    "core",
    "audit",
    "closedloop",
    "nn",
    "learn",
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
    """Run one ``tafsm`` command; return its exit code.

    Exit codes: 0 as expected; 1 a property failed, findings, or the supervisor refused;
    2 a usage, input or model error (one line on standard error naming the flag, file or
    element); 3 an internal error -- a bug in tafsm, reported as such and never as an answer
    (``TAFSM_DEBUG=1`` prints the traceback); 130 interrupted (Ctrl-C); 141 standard output was
    closed early (``tafsm check vtxo | head``).
    """
    try:
        code = _main(argv)
        sys.stdout.flush()
        return code
    except KeyboardInterrupt:
        b = Budget.last_tripped
        if b is not None and b.tripped in ("timeout", "memory"):
            print(f"tafsm: stopped: {b.describe()}", file=sys.stderr)
            return EXIT_FAIL
        print("tafsm: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_PIPE
    except OSError as exc:
        if _is_stdout_error(exc):
            _silence_stdout()
            print(f"tafsm: error: cannot write to standard output: {exc.strerror or exc}",
                  file=sys.stderr)
            return EXIT_USAGE
        raise


def _is_stdout_error(exc: OSError) -> bool:
    import errno

    return exc.errno in (errno.ENOSPC, errno.EPIPE, errno.EIO, errno.EBADF, errno.EFBIG)


def _silence_stdout() -> None:
    """Point file descriptor 1 at /dev/null so that the interpreter's final flush of what is
    still buffered cannot fail again (and print "Exception ignored ...")."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else EXIT_USAGE)
    try:
        return int(a.fn(a))
    except (UsageError, ModelError) as exc:
        print(f"tafsm: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except SupervisorError as exc:
        print(f"tafsm: supervisor error: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except SemanticsError as exc:  # the model raised while it ran (an update out of range)
        print(f"tafsm: model error at run time: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except RecursionError:
        print("tafsm: error: the input is nested too deeply to be read (Python's recursion "
              "limit); simplify the expression or query", file=sys.stderr)
        return EXIT_USAGE
    except MemoryError:
        print("tafsm: error: out of memory (the model or its analysis is too large; "
              "--max-memory bounds the checks)", file=sys.stderr)
        return EXIT_USAGE
    except (KeyboardInterrupt, BrokenPipeError):
        raise
    except OSError as exc:
        if getattr(exc, "filename", None) is None:
            raise
        print(f"tafsm: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    except TafsmError as exc:
        if isinstance(exc, InternalError):
            return _internal(exc)
        print(f"tafsm: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:  # noqa: BLE001 - a bug: say so, never as an answer
        return _internal(exc)


def _internal(exc: BaseException) -> int:
    import os
    import traceback

    print(f"tafsm: internal error (a bug in tafsm {__version__}, please report it): "
          f"{type(exc).__name__}: {str(exc)[:500]}", file=sys.stderr)
    if os.environ.get("TAFSM_DEBUG") == "1":
        traceback.print_exception(exc, file=sys.stderr)
    else:
        print("tafsm: set TAFSM_DEBUG=1 to print the traceback", file=sys.stderr)
    return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
