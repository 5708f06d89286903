"""Audit folders for certification: evidence, report, independent re-check, diff.

Modules (none imports ``plants`` or ``torch``; results from there arrive as extension sections):

:mod:`~verification.audit.build`
    ``tafsm audit``: runs lint and the engines (catalogue with both engines, robustness,
    synthesis) and writes the folder (``evidence.json``, ``run.json``, ``report.html``,
    exports, SMT-LIB obligations, traces, ``MANIFEST``).
:mod:`~verification.audit.check`
    ``tafsm audit check``: the independent re-check; imports no engine code.
:mod:`~verification.audit.diff`
    ``tafsm audit diff``: verdicts, evidence and model elements that changed.
:mod:`~verification.audit.canon`, :mod:`~verification.audit.elements`,
:mod:`~verification.audit.proofs`, :mod:`~verification.audit.sections`,
:mod:`~verification.audit.html`
    canonical JSON and manifests, model elements with source lines, proof obligations as
    SMT-LIB (and fresh Z3 / cvc5 solvers for them), the extension-section schema, the report.

Nothing is imported here, so that ``audit check`` loads only what it needs (see docs/audit.md).
"""
