"""Errors of the closed-loop layer (bad bindings, queries, campaign files).

>>> issubclass(BindingError, ClosedLoopError) and issubclass(ClosedLoopError, ValueError)
True
"""

from __future__ import annotations

__all__ = ["BindingError", "CampaignError", "ClosedLoopError", "QueryError"]


class ClosedLoopError(ValueError):
    """Base class of the errors raised on bad input by :mod:`plants.closedloop`."""


class BindingError(ClosedLoopError):
    """A binding (location -> controller, plant condition -> event) is malformed."""


class QueryError(ClosedLoopError):
    """A statistical query cannot be parsed or refers to an unknown element."""


class CampaignError(ClosedLoopError):
    """A campaign specification or results file is unusable."""
