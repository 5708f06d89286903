"""Safe XML: an expat reader that refuses DOCTYPE internal subsets, entity declarations and
external entities, and fetches nothing (XXE-safe)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from xml.parsers import expat

from ...errors import ModelError, SourceRef





# --------------------------------------------------------------------------------------------
# safe XML


@dataclass
class XNode:
    """An XML element: tag, attributes, children, text and the line it (and its text) starts."""

    tag: str
    attrs: dict[str, str]
    line: int
    children: list[XNode] = field(default_factory=list)
    parts: list[str] = field(default_factory=list, repr=False)
    text_line: int | None = None

    @property
    def text(self) -> str:
        return "".join(self.parts)

    def find(self, tag: str) -> XNode | None:
        for c in self.children:
            if c.tag == tag:
                return c
        return None

    def findall(self, tag: str) -> list[XNode]:
        return [c for c in self.children if c.tag == tag]


class _Refused(Exception):
    def __init__(self, msg: str, line: int):
        self.msg = msg
        self.line = line


def parse_xml(data: str | bytes, filename: str = "<string>") -> XNode:
    """Parse XML safely: no DTD internal subset, no entity declarations, no external entities
    (nothing is ever fetched).  Malformed XML raises :class:`ModelError` with the line.

    >>> parse_xml("<a><b x='1'>hi</b></a>").children[0].text
    'hi'
    """
    if isinstance(data, str):
        parser = expat.ParserCreate(encoding="utf-8")
        raw = data.encode("utf-8")
    else:
        parser = expat.ParserCreate()
        raw = data
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[XNode] = []
    root: list[XNode] = []

    def line() -> int:
        return parser.CurrentLineNumber

    def start(tag: str, attrs: dict[str, str]) -> None:
        n = XNode(tag, dict(attrs), line())
        if stack:
            stack[-1].children.append(n)
        else:
            root.append(n)
        stack.append(n)

    def end(tag: str) -> None:
        stack.pop()

    def chars(s: str) -> None:
        if stack:
            n = stack[-1]
            if n.text_line is None:
                n.text_line = line()
            n.parts.append(s)

    def doctype(name: str, sysid: str | None, pubid: str | None, has_internal: int) -> None:
        if has_internal:
            raise _Refused("a DOCTYPE with an internal subset (entity or DTD declarations) is "
                           "refused (XXE protection)", line())

    def entity(*args: Any) -> None:
        raise _Refused("an ENTITY declaration is refused (XXE protection)", line())

    def external(*args: Any) -> int:
        raise _Refused("an external entity reference is refused (XXE protection)", line())

    def skipped(name: str, is_parameter_entity: int) -> None:
        # expat skips (drops) an undefined entity when the DOCTYPE names an external DTD
        raise _Refused(f"undefined entity &{name}; (entities other than the five XML ones "
                       "are refused)", line())

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = entity
    parser.UnparsedEntityDeclHandler = entity
    parser.NotationDeclHandler = entity
    parser.ExternalEntityRefHandler = external
    parser.SkippedEntityHandler = skipped
    try:
        parser.Parse(raw, True)
    except _Refused as exc:
        raise ModelError(exc.msg, "XML", SourceRef(filename, exc.line)) from None
    except LookupError as exc:  # an XML declaration naming an encoding Python does not know
        raise ModelError(f"unsupported XML encoding: {exc}", "XML",
                         SourceRef(filename, 1)) from None
    except expat.ExpatError as exc:
        msg = expat.errors.messages.get(exc.code, str(exc)) if hasattr(exc, "code") else str(exc)
        raise ModelError(f"malformed XML: {msg} (column {exc.offset + 1})", "XML",
                         SourceRef(filename, exc.lineno)) from None
    if not root:
        raise ModelError("empty XML document", "XML", SourceRef(filename, 1))
    return root[0]


# --------------------------------------------------------------------------------------------
# scopes and symbols


