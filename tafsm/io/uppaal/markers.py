"""tafsm's machine-readable markers (``@tafsm {...}``) and documentation in UPPAAL comments."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from typing import Any




#: Marker that introduces tafsm's machine-readable metadata inside UPPAAL comments.
MARKER = "@tafsm"
_MARKER_RE = re.compile(r"@tafsm\s+(\{.*\})")


def _comment_body(c: str) -> str:
    return c[2:].strip() if c.startswith("//") else c[2:-2].strip()


def _doc_of(comments: list[tuple[int, str]], skip_first: bool = False) -> str:
    """The element's documentation: its ``// about: ...`` comment lines."""
    lines = []
    for _, c in comments:
        for ln in _comment_body(c).splitlines():
            ln = ln.strip().lstrip("*").strip()
            if ln.startswith("about:"):
                lines.append(ln[6:].strip())
    return "\n".join(lines)


def _doc_before(by_line: dict[int, list[str]], line: int) -> str:
    """``// doc: ...`` comment lines directly above ``line`` (a declaration's doc)."""
    out: list[str] = []
    k = line - 1
    while k in by_line:
        texts = [_comment_body(c) for c in by_line[k]]
        docs = [t[4:].strip() for t in texts if t.startswith("doc:")]
        if not docs or len(docs) != len(texts):
            break
        out[:0] = docs
        k -= 1
    return "\n".join(out)


def _query_description(comment: str, qid: str, generated: bool) -> str:
    lines = [ln for ln in comment.splitlines() if MARKER not in ln]
    if generated:  # written by tafsm: drop the lines it generated
        lines = [ln for ln in lines if not ln.startswith(("Expected:", "Bounded response ("))]
        if lines:
            lines[0] = re.sub(r"^" + re.escape(qid) + r"(\s*\([^)]*\))?:?\s*", "", lines[0])
    return "\n".join(lines).strip()


def _only_comment(s: str) -> bool:
    s = s.strip()
    while s:
        if s.startswith("//"):
            nl = s.find("\n")
            s = "" if nl < 0 else s[nl + 1:].strip()
        elif s.startswith("/*"):
            end = s.find("*/")
            s = "" if end < 0 else s[end + 2:].strip()
        else:
            return False
    return True


def _comment_id(comment: str) -> str | None:
    """A leading requirement id such as ``S1:`` or ``REQ-3:`` (with a digit, or all capitals)."""
    m = re.match(r"\s*([A-Za-z][A-Za-z0-9_.\-]*)\s*[:\]\)]", comment)
    if m and len(m.group(1)) <= 40:
        ident = m.group(1)
        if any(ch.isdigit() for ch in ident) or ident.isupper():
            return ident
    return None


def _comment_expected(comment: str) -> str | None:
    c = comment.lower()
    m = re.search(r"expect(?:ed|s)?\s*(?:outcome|result)?\s*[:=]?\s*(holds|fails|true|false|"
                  r"satisfied|not satisfied|unsatisfied|violated)", c)
    if not m:
        if re.search(r"\b(should|must) (not )?(be )?(hold|satisfied)", c):
            return "fails" if re.search(r"\b(should|must) not", c) else "holds"
        return None
    v = m.group(1)
    return "holds" if v in ("holds", "true", "satisfied") else "fails"


# --------------------------------------------------------------------------------------------
# expressions: parse tree -> IR (labels) and -> function language




_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_name(v: Any) -> bool:
    return isinstance(v, str) and _NAME.fullmatch(v) is not None


def _is_str(v: Any) -> bool:
    return isinstance(v, str)


#: What each key of a marker must hold (a check and its description); other keys are ignored.
_MARKER_KEYS: dict[str, tuple[Callable[[Any], bool], str]] = {
    "param": (_is_name, "a name"), "input": (_is_name, "a channel name"),
    "env": (_is_name, "a template name"), "var": (_is_name, "a name"),
    "lo": (_is_int, "an integer"), "hi": (_is_int, "an integer"),
    "default": (lambda v: v is None or _is_int(v), "an integer or null"),
    "priority": (lambda v: v is None or _is_int(v), "an integer or null"),
    "unit": (_is_str, "a string"), "network": (_is_str, "a string"),
    "time_unit": (_is_str, "a string"), "init": (_is_str, "a string"),
    "id": (lambda v: v is None or _is_str(v), "a string"),
    "formula": (_is_str, "a string"), "kind": (_is_str, "a string"),
    "expected": (lambda v: v is None or v in ("holds", "fails"), "\"holds\", \"fails\" or null"),
    "name": (lambda v: v is None or _is_str(v), "a string"),
    "safe": (lambda v: isinstance(v, bool), "true or false"),
}


def marker_problem(d: dict[str, Any]) -> str | None:
    """Why a decoded ``@tafsm`` marker is malformed (a key holding the wrong type), or None.

    >>> marker_problem({"param": "u2", "lo": 8, "hi": 72})
    >>> marker_problem({"param": "u2", "lo": "eight"})
    "@tafsm marker: 'lo' must be an integer, not 'eight'"
    """
    for key, value in d.items():
        rule = _MARKER_KEYS.get(key)
        if rule is not None and not rule[0](value):
            shown = repr(value)
            if len(shown) > 40:
                shown = shown[:37] + "..."
            return f"{MARKER} marker: '{key}' must be {rule[1]}, not {shown}"
    return None


def decode_marker(text: str) -> dict[str, Any] | None:
    """The JSON object of a marker, or None when it is not one; raises ValueError (with the
    reason) when it is malformed: unreadable, nested too deeply, or a key of the wrong type."""
    try:
        d = json.loads(text)
    except RecursionError:
        raise ValueError(f"{MARKER} marker nested too deeply") from None
    except ValueError:
        raise ValueError(f"unreadable {MARKER} marker {text[:60]!r}") from None
    if not isinstance(d, dict):
        return None
    problem = marker_problem(d)
    if problem is not None:
        raise ValueError(problem)
    return d


def _comment_meta(text: str, fail: Callable[[str], Any] | None = None) -> tuple[dict[str, Any], str]:
    """The markers and the documentation of a comment label; a malformed marker is reported
    through ``fail`` (when given) or left in the documentation."""
    meta: dict[str, Any] = {}
    doc_lines = []
    for ln in text.splitlines():
        m = _MARKER_RE.search(ln)
        if m:
            try:
                d = decode_marker(m.group(1))
            except ValueError as exc:
                if fail is not None:
                    fail(str(exc))
                d = None
            if isinstance(d, dict):
                meta.update(d)
                continue
        if ln.strip().startswith("tafsm:"):
            continue
        doc_lines.append(ln)
    return meta, "\n".join(doc_lines).strip()


# --------------------------------------------------------------------------------------------
# entry points


