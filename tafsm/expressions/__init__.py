"""The one expression back-end layer: name bindings, C integer arithmetic, interval analysis
and the IR-to-Z3 translation, shared by every back end.

================================  ===========================================================
module                            what it holds
================================  ===========================================================
:mod:`tafsm.expressions.bindings`  the resolver: what a name means in a scope, as small frozen
                                   dataclasses (:class:`~tafsm.expressions.bindings.VarBinding`
                                   ...), never tagged tuples
:mod:`tafsm.expressions.carith`    C integer division, remainder and the other operators,
                                   concretely (:func:`~tafsm.expressions.carith.c_div`) and on
                                   Z3 terms (:func:`~tafsm.expressions.carith.z3_c_div`)
:mod:`tafsm.expressions.intervals` interval arithmetic and the one interval / constant-folding
                                   analysis of IR integer expressions
:mod:`tafsm.expressions.z3terms`   the one IR-to-Z3 translator (a term, its definedness and a
                                   static interval)
================================  ===========================================================

Every back end (runtime semantics, lint, TChecker export, UPPAAL import, the zone checker's
queries, the SMT encoding and the symbolic executor of C-like functions) uses these.  The
certificate checker (:mod:`verification.certificates`) alone keeps an independent translator,
on purpose: it re-validates proofs without trusting this code.
"""
