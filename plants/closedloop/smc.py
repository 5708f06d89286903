r"""Statistical model checking of the closed loop: estimates with exact intervals, and SPRT.

* :func:`clopper_pearson` -- the exact (conservative) binomial confidence interval:
  ``[B(α/2; k, n-k+1), B(1-α/2; k+1, n-k)]`` with ``B`` the beta quantile.
* :class:`SPRT` -- Wald's sequential probability ratio test of ``H0: p >= p0 + δ`` against
  ``H1: p <= p0 - δ`` (UPPAAL's ``Pr[...] >= p0`` with indifference region ``δ``), error
  bounds ``α`` (reject H0 wrongly) and ``β`` (accept H0 wrongly).  Runs are consumed in
  index order, so the decision and the number of runs it needed do not depend on the order
  in which a parallel campaign finishes them.

Examples
--------
>>> lo, hi = clopper_pearson(0, 100)
>>> lo, round(hi, 4)
(0.0, 0.0362)
>>> t = SPRT(p0=0.9, delta=0.05)
>>> for _ in range(200):
...     if t.add(True):
...         break
>>> t.decision, t.n
('accept', 27)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from scipy.stats import beta as _beta  # type: ignore[import-untyped]

from .errors import QueryError

__all__ = ["SPRT", "clopper_pearson", "estimate_summary"]


def clopper_pearson(k: int, n: int, alpha: float = 0.05) -> tuple[float, float]:
    """Exact two-sided ``1 - alpha`` confidence interval for a binomial proportion ``k/n``.

    Raises
    ------
    ValueError
        If ``n < 1``, ``k`` outside ``[0, n]`` or ``alpha`` outside ``(0, 1)``.
    """
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n >= 1; got k={k}, n={n}")
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1); got {alpha}")
    lo = 0.0 if k == 0 else float(_beta.ppf(alpha / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(_beta.ppf(1 - alpha / 2, k + 1, n - k))
    return lo, hi


@dataclass
class SPRT:
    """Wald's SPRT for ``Pr >= p0`` with indifference ``delta`` (see the module docstring).

    ``add(x)`` consumes one Bernoulli outcome and returns True once decided; ``decision`` is
    ``"accept"`` (``Pr >= p0``), ``"reject"`` or None (undecided).
    """

    p0: float
    delta: float = 0.01
    alpha: float = 0.05
    beta: float = 0.05
    n: int = 0
    k: int = 0
    llr: float = 0.0
    decision: str | None = None
    _a: float = field(init=False, repr=False)
    _b: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not 0.0 < self.p0 < 1.0:
            raise QueryError(f"SPRT: p must be in (0, 1); got {self.p0}")
        if not (0.0 < self.delta and self.p0 - self.delta > 0.0 and self.p0 + self.delta < 1.0):
            raise QueryError(f"SPRT: indifference region p ± δ = {self.p0} ± {self.delta} must "
                             "lie inside (0, 1)")
        for name in ("alpha", "beta"):
            v = getattr(self, name)
            if not 0.0 < v < 0.5:
                raise QueryError(f"SPRT: {name} must be in (0, 0.5); got {v}")
        self._a = math.log((1 - self.beta) / self.alpha)  # accept H1 (reject Pr >= p0)
        self._b = math.log(self.beta / (1 - self.alpha))  # accept H0

    def add(self, x: bool) -> bool:
        """Consume one outcome; True when the test has decided."""
        if self.decision is not None:
            return True
        p_h0, p_h1 = self.p0 + self.delta, self.p0 - self.delta
        self.n += 1
        if x:
            self.k += 1
            self.llr += math.log(p_h1 / p_h0)
        else:
            self.llr += math.log((1 - p_h1) / (1 - p_h0))
        if self.llr >= self._a:
            self.decision = "reject"
        elif self.llr <= self._b:
            self.decision = "accept"
        return self.decision is not None

    def to_json(self) -> dict[str, Any]:
        return {"p0": self.p0, "delta": self.delta, "alpha": self.alpha, "beta": self.beta,
                "runs": self.n, "successes": self.k, "llr": self.llr,
                "decision": self.decision}


def estimate_summary(outcomes: list[bool], alpha: float = 0.05) -> dict[str, Any]:
    """Point estimate, Clopper–Pearson interval and counts of a list of outcomes."""
    n = len(outcomes)
    k = sum(1 for o in outcomes if o)
    lo, hi = clopper_pearson(k, n, alpha)
    return {"runs": n, "successes": k, "estimate": k / n, "confidence": 1 - alpha,
            "interval": [lo, hi]}
