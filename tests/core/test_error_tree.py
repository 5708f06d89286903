"""One error tree: engine bugs are :class:`InternalError` (exit 3), budgets are
:class:`BudgetExceeded`, usage errors are :class:`UsageError` (a :class:`ModelError`)."""

from __future__ import annotations

import pytest

from tafsm.cli import main
from tafsm.errors import BudgetExceeded, InternalError, ModelError, TafsmError, UsageError


def test_the_engines_bug_classes_are_internal_errors():
    from verification.algorithms.reach import StateLimitExceeded
    from verification.check import EngineDisagreement
    from verification.smt.bmc import TraceReplayBug
    from verification.smt.engine import SMTUsageError
    from verification.zg.trace import ConcretisationError

    for cls in (ConcretisationError, TraceReplayBug, EngineDisagreement):
        assert issubclass(cls, InternalError)
    assert issubclass(StateLimitExceeded, BudgetExceeded)
    assert not issubclass(StateLimitExceeded, InternalError)
    assert not issubclass(ModelError, InternalError)
    assert issubclass(SMTUsageError, UsageError) and issubclass(UsageError, ModelError)
    assert issubclass(InternalError, TafsmError) and issubclass(BudgetExceeded, TafsmError)


def test_a_new_internal_error_is_exit_3_and_never_unknown(capsys, monkeypatch):
    """Any subclass counts, including one the CLI has never heard of."""
    import verification.check

    class FreshBug(InternalError):
        pass

    def boom(*a, **k):
        raise FreshBug("an invariant of the engine broke")

    monkeypatch.setattr(verification.check, "check", boom)
    code = main(["check", "vtxo", "--query", "E<> Mission.End"])
    out, err = capsys.readouterr()
    assert code == 3 and "UNKNOWN" not in out
    assert "internal error" in err and "FreshBug" in err and "Traceback" not in err


@pytest.mark.parametrize("exc", [BudgetExceeded("more than 10 states"),
                                 ModelError("bad model", "network n")])
def test_a_budget_or_model_error_is_not_internal(capsys, monkeypatch, exc):
    import verification.check

    def boom(*a, **k):
        raise exc

    monkeypatch.setattr(verification.check, "check", boom)
    code = main(["check", "vtxo", "--query", "E<> Mission.End"])
    _, err = capsys.readouterr()
    assert code != 3 and "internal error" not in err
