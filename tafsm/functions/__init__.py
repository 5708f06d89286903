"""C-like functions and expressions imported from UPPAAL models, as IR extension nodes.

More than half of the public UPPAAL models keep data structures in small C-like functions (the
classic train-gate demo keeps its queue with ``enqueue``/``dequeue``/``front``/``tail``).  This
module gives such code a meaning that every back end shares:

* a small *function language* (:class:`FunctionDef` and the ``F*``/``S*`` node classes):
  ``int``/``bool`` locals and parameters (by value, or ``int &x`` by reference), bounded-int
  arrays, ``if``/``else``, bounded ``for``/``while``/``do``, ``return`` and calls between
  functions.  Functions never touch clocks; every loop terminates (see :data:`LOOP_CAP`);
* three IR extension nodes that embed it in guards and updates: :class:`CInt` (an integer
  expression such as ``front()``), :class:`CBool` (a condition such as ``full()``) and
  :class:`CStmt` (an update statement such as ``enqueue(e)``, carried by
  :class:`tafsm.ir.Effect`);
* one interpreter (the ``compile`` / ``compile_effect`` hooks that
  :class:`tafsm.semantics.System` calls), used by the runtime supervisor, trace replay and the
  zone checker alike;
* a symbolic executor (:class:`SymbolicEnv`) that unrolls the same code over the declared
  loop bounds into Z3 terms, for the SMT engine.

Semantics (UPPAAL's, as far as the subset goes): integers are mathematical integers checked
against their declared ranges on every assignment (a by-value parameter is assigned its
argument); an out-of-range assignment or array index raises :class:`tafsm.errors.RangeError`;
``/`` and ``%`` are C's (truncating); ``&&``, ``||`` and ``?:`` short-circuit; arguments and
operands are evaluated left to right, an assignment's target before its value; a function
without ``return`` returns 0.

Termination: a ``for (i : int[a, b])`` loop runs ``b - a + 1`` times.  A C-style ``for`` or a
``while``/``do`` loop has a *static bound* when the importer can see one (``i = c`` just before
or in the ``for`` header, ``i < E`` / ``i <= E`` / ``i != E`` with ``E`` bounded by declared
ranges, ``i++`` / ``i += k`` the only change of ``i`` in the body, no ``return`` in between is
needed); otherwise it runs under :data:`LOOP_CAP`: an execution that needs more iterations
raises :class:`tafsm.errors.SemanticsError` naming the function and the line.  The symbolic
executor unrolls a loop its static bound times, or ``max_unroll`` times for capped loops, and
says (``SymbolicEnv.complete``) whether that sufficed.

>>> from tafsm.functions import FunctionDef, FParam, FType, SBlock, SReturn, FBin, FLocal, FNum
>>> t = FType("int", 0, 10)
>>> inc = FunctionDef("inc", None, t, (FParam("v", 0, t),),
...                   SBlock((SReturn(FBin("+", FLocal("v", 0, t), FNum(1))),)), 1)
>>> print(inc)
int[0,10] inc(int[0,10] v)
{
    return v + 1;
}
"""

from .ast import (
    INT_MAX,
    INT_MIN,
    LOOP_CAP,
    MAX_SHIFT,
    FAssign,
    FBin,
    FCall,
    FCond,
    FExpr,
    FIncDec,
    FIndex,
    FLocal,
    FModel,
    FNum,
    FParam,
    FStmt,
    FType,
    FunctionDef,
    FUn,
    SBlock,
    SDo,
    SExpr,
    SFor,
    SIf,
    SLocal,
    SRange,
    SReturn,
    SWhile,
    writes_model,
)
from .nodes import CBool, CInt, CStmt
from .symbolic import PRUNE_RLIMIT, SymbolicEnv, symbolic_call
from .text import fexpr_text

__all__ = [
    "LOOP_CAP",
    "MAX_SHIFT",
    "INT_MIN",
    "INT_MAX",
    "FType",
    "FParam",
    "FunctionDef",
    "FExpr",
    "FStmt",
    "FNum",
    "FLocal",
    "FModel",
    "FIndex",
    "FUn",
    "FBin",
    "FCond",
    "FAssign",
    "FIncDec",
    "FCall",
    "SBlock",
    "SLocal",
    "SExpr",
    "SIf",
    "SWhile",
    "SDo",
    "SFor",
    "SRange",
    "SReturn",
    "CInt",
    "CBool",
    "CStmt",
    "PRUNE_RLIMIT",
    "SymbolicEnv",
    "symbolic_call",
    "fexpr_text",
    "writes_model",
]
