"""UPPAAL text of the function language (parenthesised where needed; the text parses back
to the same tree).

>>> from tafsm.functions.ast import FBin, FNum, FUn
>>> fexpr_text(FBin("*", FBin("+", FNum(1), FNum(2)), FUn("-", FNum(3))))
'(1 + 2) * -(3)'
"""

from __future__ import annotations

from .ast import (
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
    FStmt,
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
)

__all__ = ["fexpr_text", "stmt_text", "atomic_text"]

_FPREC = {"||": 4, "&&": 5, "|": 6, "^": 7, "&": 8, "==": 9, "!=": 9, "<": 10, "<=": 10,
          ">=": 10, ">": 10, "<?": 11, ">?": 11, "<<": 12, ">>": 12, "+": 13, "-": 13,
          "*": 14, "/": 14, "%": 14}


def fexpr_text(e: FExpr, prec: int = 0) -> str:
    """UPPAAL text of a function-language expression (parenthesised where needed; the text
    parses back to the same tree)."""
    if isinstance(e, FNum):
        return str(e.value)
    if isinstance(e, (FLocal, FModel)):
        return e.name
    if isinstance(e, FIndex):
        return f"{fexpr_text(e.base, 20)}[{fexpr_text(e.index)}]"
    if isinstance(e, FCall):
        return f"{e.fn.name}({', '.join(fexpr_text(a, 3) for a in e.args)})"
    if isinstance(e, FIncDec):
        t = fexpr_text(e.target, 20)
        s = f"{e.op}{t}" if e.prefix else f"{t}{e.op}"
        return s if prec <= 15 else f"({s})"
    if isinstance(e, FUn):
        a = fexpr_text(e.arg, 16)
        s = f"-({a})" if e.op == "-" and isinstance(e.arg, FNum) else f"{e.op}{a}"
        return s if prec <= 15 else f"({s})"
    if isinstance(e, FBin):
        p = _FPREC[e.op]
        s = f"{fexpr_text(e.left, p)} {e.op} {fexpr_text(e.right, p + 1)}"
        return s if prec <= p else f"({s})"
    if isinstance(e, FCond):
        s = f"{fexpr_text(e.cond, 4)} ? {fexpr_text(e.then, 3)} : {fexpr_text(e.other, 3)}"
        return s if prec <= 3 else f"({s})"
    if isinstance(e, FAssign):
        s = f"{fexpr_text(e.target, 3)} {e.op} {fexpr_text(e.value, 2)}"
        return s if prec <= 2 else f"({s})"
    raise TypeError(f"cannot print {e!r}")


def stmt_text(s: FStmt, depth: int) -> str:
    pad = "    " * depth
    if isinstance(s, SBlock):
        inner = "".join(stmt_text(x, depth + 1) for x in s.items)
        return f"{pad}{{\n{inner}{pad}}}\n"
    if isinstance(s, SLocal):
        init = ""
        if isinstance(s.init, tuple):
            init = " = {" + ", ".join(fexpr_text(e, 3) for e in s.init) + "}"
        elif s.init is not None:
            init = f" = {fexpr_text(s.init, 3)}"
        return f"{pad}{s.type.decl_text(s.name)}{init};\n"
    if isinstance(s, SExpr):
        return f"{pad}{fexpr_text(s.expr)};\n"
    if isinstance(s, SReturn):
        return f"{pad}return{'' if s.value is None else ' ' + fexpr_text(s.value)};\n"
    if isinstance(s, SIf):
        out = f"{pad}if ({fexpr_text(s.cond)})\n{_sub(s.then, depth)}"
        if s.other is not None:
            out += f"{pad}else\n{_sub(s.other, depth)}"
        return out
    if isinstance(s, SWhile):
        return f"{pad}while ({fexpr_text(s.cond)})\n{_sub(s.body, depth)}"
    if isinstance(s, SDo):
        return f"{pad}do\n{_sub(s.body, depth)}{pad}while ({fexpr_text(s.cond)});\n"
    if isinstance(s, SFor):
        part = lambda e: "" if e is None else fexpr_text(e)
        return (f"{pad}for ({part(s.init)}; {part(s.cond)}; {part(s.step)})\n"
                f"{_sub(s.body, depth)}")
    if isinstance(s, SRange):
        return f"{pad}for ({s.name} : int[{s.lo},{s.hi}])\n{_sub(s.body, depth)}"
    raise TypeError(f"cannot print {s!r}")


def _sub(s: FStmt, depth: int) -> str:
    """A nested statement: always a braced block, so the text reparses to the same tree."""
    if isinstance(s, SBlock):
        return stmt_text(s, depth)
    return stmt_text(SBlock((s,)), depth)


def atomic_text(e: FExpr) -> str:
    if isinstance(e, (FCall, FNum, FLocal, FModel, FIndex)):
        return fexpr_text(e)
    return f"({fexpr_text(e)})"
