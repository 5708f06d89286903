"""tafsm's machine-readable markers (``@tafsm {...}``) and documentation in UPPAAL comments."""

from __future__ import annotations

import json
import re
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




def _comment_meta(text: str) -> tuple[dict[str, Any], str]:
    meta: dict[str, Any] = {}
    doc_lines = []
    for ln in text.splitlines():
        m = _MARKER_RE.search(ln)
        if m:
            try:
                d = json.loads(m.group(1))
            except ValueError:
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


