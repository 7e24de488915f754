"""Reads BT.CPP 4 XML text or files, with their ``<include>``s, into :mod:`aiobt.xml.model`.

Mirrors the loading half of BT.CPP ``src/xml_parsing.cpp`` (``loadDocImpl`` and the structural
checks of ``VerifyXML``); the checks that need the registered nodes (unknown IDs, child counts
per node type, ports) belong to the builder.

Checked here, each failure an :class:`~aiobt.errors.XMLError` with the file and line:

* input: the size bound (before parsing); no DTD or ``<!DOCTYPE>`` at all (found in the prolog
  before the parser runs, so no entity is ever expanded; the parser is also set to load no DTD,
  no external entity and nothing from the network, and whatever slips past the prolog scan,
  e.g. in an exotic encoding, is refused after parsing); well-formedness (the parser's message,
  line and column), except that a bare ``&`` (one that starts no reference, as in a script's
  ``a && b``) is kept as text, as BT.CPP's tinyxml2 keeps it; nesting depth and element count
  (never a ``RecursionError``: nothing here recurses);
* ``<root>``: its name, ``BTCPP_format`` (absent: a warning; anything but ``"4"``: an error),
  at most one ``<TreeNodesModel>``;
* ``<BehaviorTree>``: exactly one child, the ``ID`` rules, tree IDs unique in the whole read;
* node elements: the explicit forms need ``ID``, compact ones must not have it, ``<SubTree>``
  needs ``ID`` and no children, model names (tree IDs, SubTree IDs, compact tags) and
  instance names (``name``) are valid (BT.CPP 4.9+ rules), but a tree ID may hold spaces (a
  warning: BT.CPP 4.8 and MoveIt Pro objectives allow them, 4.9+ refuse them);
* ``<TreeNodesModel>``: ``SubTree`` entries need ``ID``, their ports a valid ``name``;
* ``<include path>``: relative to the including file's directory, confined to the include root,
  absolute paths only when allowed, no ``ros_pkg``, no cycles, bounded nesting.

Differs from BT.CPP on purpose: a ``BTCPP_format`` other than ``"4"`` is refused; two trees
with the same ID are an error (BT.CPP silently keeps the last); a file reached twice through
``<include>`` without a cycle (a diamond) is loaded once; includes are confined as above; an
unknown entity reference (``&nbsp;``) is an error (tinyxml2 keeps it as text); tree IDs with
spaces load (BT.CPP 4.9+ refuse them).

Remarks that do not stop the load (a missing ``BTCPP_format``, an ignored element, a tree ID
with spaces) are :class:`~aiobt.errors.LoadWarning` objects in ``Document.warnings``; the
factory issues them with :func:`warnings.warn`.
"""

from __future__ import annotations

__all__ = (
    "DEFAULT_LIMITS",
    "ReaderLimits",
    "read_file",
    "read_text",
)

import os
import re
import stat
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, TypeAlias

from lxml import etree

from aiobt.errors import LoadWarning, XMLError
from aiobt.xml.model import (
    EXPLICIT_TAGS,
    SUBTREE_TAG,
    Document,
    NodeElement,
    NodeModel,
    PortDirection,
    PortModel,
    TreeDefinition,
)

_ROOT_TAG: Final = "root"
_TREE_TAG: Final = "BehaviorTree"
_MODELS_TAG: Final = "TreeNodesModel"
_INCLUDE_TAG: Final = "include"
_FORMAT_ATTR: Final = "BTCPP_format"
_MAIN_TREE_ATTR: Final = "main_tree_to_execute"
_SUPPORTED_FORMAT: Final = "4"
_XML_NAMESPACE: Final = "http://www.w3.org/XML/1998/namespace"

#: What libxml2 allows with ``huge_tree`` (set so that our own, lower ``max_depth`` decides;
#: the other limits ``huge_tree`` lifts are covered by ``max_bytes`` and the refused DTDs).
_PARSER_DEPTH_LIMIT: Final = 2048

_PORT_DIRECTIONS: Final[dict[str, PortDirection]] = {
    "input_port": "input",
    "output_port": "output",
    "inout_port": "inout",
}

#: BT.CPP basic_types.cpp ``findForbiddenChar``: ASCII controls and `` <>&"'/\:*?|.``;
#: non-ASCII characters are allowed.
_FORBIDDEN_CHAR: Final = re.compile(r"[\x00-\x1f\x7f <>&\"'/\\:*?|.]")
#: BT.CPP xml_parsing.cpp ``validateInstanceName``: ASCII controls but tab, LF and CR.
_INSTANCE_NAME_CONTROL: Final = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")

#: BT.CPP basic_types.cpp ``IsReservedAttribute``: pre/post conditions, name, ID, _autoremap.
_RESERVED_ATTRIBUTES: Final = frozenset(
    {
        "_failureIf",
        "_successIf",
        "_skipIf",
        "_while",
        "_onSuccess",
        "_onFailure",
        "_onHalted",
        "_post",
        "name",
        "ID",
        "_autoremap",
    }
)

_MISSING_FORMAT_WARNING: Final = (
    'The first tag of the XML (<root>) should contain the attribute [BTCPP_format="4"]'
)
#: A tree ID with spaces (``ID="Pick Object"``): loaded, with this warning.
_SPACED_TREE_ID: Final = (
    "the tree ID '{}' contains spaces: aiobt loads it as BehaviorTree.CPP 4.8 does (MoveIt "
    "Pro names its objectives so), but BehaviorTree.CPP 4.9 and later refuse it"
)

# Everything in a prolog that may precede <!DOCTYPE: whitespace, the XML declaration, PIs and
# comments. Scanned by hand (see _find_doctype), never with a backtracking regex.
_WHITESPACE: Final = re.compile(rb"[ \t\r\n]+")
_LXML_LOCATION_SUFFIX: Final = re.compile(r", line \d+, column \d+$")

# A bare '&' (one that starts no entity or character reference, e.g. the '&&' of a script),
# outside comments, CDATA sections and PIs: tinyxml2, BT.CPP's parser, keeps it as text,
# libxml2 refuses the document. Such '&' are swapped for DEL before parsing (one byte for one,
# so every line and column stays exact) and swapped back in the parsed values; documents that
# hold a DEL of their own are left as they are. References (&amp; &#38; &name;) are untouched:
# an unknown entity is still an error, and no entity is ever expanded.
_BARE_AMPERSAND: Final = re.compile(
    rb"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>"
    rb"|(&)(?!#[0-9]+;|#x[0-9a-fA-F]+;|[A-Za-z_:\x80-\xff][-A-Za-z0-9._:\x80-\xff]*;)",
    re.DOTALL,
)
_DEL: Final = b"\x7f"
_DEL_REFERENCE: Final = re.compile(rb"&#0*127;|&#[xX]0*7[fF];")

# In a well-formed, DTD-free document: comments, CDATA sections and PIs are skipped whole
# (a '<' inside them is not markup); any other '<' not followed by '/' opens a start tag.
_START_TAG: Final = re.compile(
    rb"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>|(<)[^/!?]",
    re.DOTALL,
)


@dataclass(frozen=True, slots=True)
class ReaderLimits:
    """Bounds on what one read may consume.

    Attributes:
        max_bytes: the size bound of each document (the top one and every included file),
            checked before parsing.
        max_depth: how deep node elements may nest, counted as BT.CPP does: the child of
            ``<BehaviorTree>`` is at depth 1. BT.CPP 4.10 refuses more than 256; aiobt
            allows 1,000 by default (its tick is safe at that depth). The XML parser itself
            refuses more than 2,048 nested elements, so values above 2,046 change nothing.
        max_elements: the number of XML elements in the whole read, includes counted.
        max_include_depth: how deeply ``<include>`` may nest below the top document.
        allow_absolute_includes: accept ``<include path="/abs/file.xml">``. The target must
            still lie inside ``include_root``; to trust every path, also set
            ``include_root=Path("/")``.
        include_root: the folder no include may resolve outside of (symbolic links are
            followed before the check). ``None``: the directory of the top file for
            :func:`read_file`, ``base_dir`` (or the working directory) for :func:`read_text`.
    """

    max_bytes: int = 16 * 1024 * 1024
    max_depth: int = 1000
    max_elements: int = 1_000_000
    max_include_depth: int = 32
    allow_absolute_includes: bool = False
    include_root: Path | None = None

    def __post_init__(self) -> None:
        for name in ("max_bytes", "max_depth", "max_elements"):
            if getattr(self, name) < 1:
                raise ValueError(f"ReaderLimits.{name} must be at least 1")
        if self.max_include_depth < 0:
            raise ValueError("ReaderLimits.max_include_depth must not be negative")


DEFAULT_LIMITS: Final = ReaderLimits()

_LineOf: TypeAlias = Callable[[etree._Element], int]


# --------------------------------------------------------------------------------------------
# Small helpers


def _where(filename: str | None, line: int | None) -> str:
    """``File "a.xml", line 3`` as XMLError writes it; ``line 3`` for text without a name."""
    parts = [f'File "{filename}"'] if filename is not None else []
    if line is not None:
        parts.append(f"line {line}")
    return ", ".join(parts) or "<text>"


def _describe_char(char: str) -> str:
    code = ord(char)
    if code < 32 or code == 127:
        return f"control character (ASCII {code})"
    return f"'{char}'"


def _forbidden_char(name: str) -> str | None:
    found = _FORBIDDEN_CHAR.search(name)
    return found.group() if found is not None else None


def _check_model_name(name: str, filename: str | None, line: int, *, tree_id: bool = False) -> None:
    """BT.CPP ``validateModelName``: tree IDs, SubTree IDs and compact element names.

    With ``tree_id``, spaces are allowed (see ``_SPACED_TREE_ID``): BT.CPP 4.8 loads such
    tree IDs, and MoveIt Pro names its objectives (trees) with their display names.
    """
    if not name or (tree_id and not name.strip(" ")):
        raise XMLError("Model/Node type name cannot be empty", filename=filename, line=line)
    if name in ("Root", "root"):
        raise XMLError(
            f"'{name}' is a reserved name and cannot be used as a node type or tree ID",
            filename=filename,
            line=line,
        )
    bad = _forbidden_char(name.replace(" ", "") if tree_id else name)
    if bad is not None:
        raise XMLError(
            f"Model name '{name}' contains forbidden character {_describe_char(bad)}",
            filename=filename,
            line=line,
        )


def _check_instance_name(name: str, filename: str | None, line: int) -> None:
    """BT.CPP ``validateInstanceName``: only control characters (but tab, CR, LF) are refused."""
    found = _INSTANCE_NAME_CONTROL.search(name)
    if found is not None:
        raise XMLError(
            f"Instance name {name!r} contains invalid control character "
            f"(ASCII {ord(found.group())})",
            filename=filename,
            line=line,
        )


def _check_port_name(name: str, filename: str | None, line: int) -> None:
    """BT.CPP ``validatePortName``, for the ports of ``SubTree`` model entries."""
    if not name:
        raise XMLError("Port name cannot be empty", filename=filename, line=line)
    if name[0] in "0123456789":
        raise XMLError(
            f"Port name '{name}' cannot start with a digit", filename=filename, line=line
        )
    bad = _forbidden_char(name)
    if bad is not None:
        raise XMLError(
            f"Port name '{name}' contains forbidden character {_describe_char(bad)}",
            filename=filename,
            line=line,
        )
    if name in _RESERVED_ATTRIBUTES:
        raise XMLError(
            f"Port name '{name}' is a reserved attribute name", filename=filename, line=line
        )


def _written_name(element: etree._Element) -> str:
    """The element name as written: ``ns:Foo`` for a prefixed one (lxml says ``{uri}Foo``)."""
    tag = element.tag
    if not tag.startswith("{"):
        return tag
    local = tag.rpartition("}")[2]
    prefix = element.prefix
    return f"{prefix}:{local}" if prefix else local


def _written_attributes(element: etree._Element) -> list[tuple[str, str]]:
    """The attributes as written, in document order (``{uri}x`` turned back into ``p:x``)."""
    items: list[tuple[str, str]] = [(str(key), str(value)) for key, value in element.items()]
    if not any(key.startswith("{") for key, _ in items):
        return items
    result: list[tuple[str, str]] = []
    for name, value in items:
        if name.startswith("{"):
            uri, _, local = name[1:].partition("}")
            prefix: str | None = "xml" if uri == _XML_NAMESPACE else None
            if prefix is None:
                for candidate, bound in element.nsmap.items():
                    if bound == uri and candidate:
                        prefix = candidate
                        break
            name = f"{prefix}:{local}" if prefix else local
        result.append((name, value))
    return result


def _child_elements(element: etree._Element) -> list[etree._Element]:
    # Comments and PIs are removed by the parser, and entity references cannot exist without
    # a DTD; the filter only guards against lxml node kinds whose tag is not a string.
    result: list[etree._Element] = []
    for child in element:
        tag: object = child.tag
        if isinstance(tag, str):
            result.append(child)
    return result


def _sourceline(element: etree._Element) -> int:
    # lxml-stubs leave ``sourceline`` untyped; it is an int, or None for built elements.
    line: object = getattr(element, "sourceline", None)
    return line if isinstance(line, int) else 0


def _ascii_view(data: bytes) -> bytes:
    """*data* in an ASCII-compatible encoding, for the byte-level scans below.

    UTF-16 and UTF-32 documents (with a BOM, or recognisable by their first ``<``) are
    transcoded to UTF-8; everything else is scanned as is (the markup is ASCII).
    """
    head = data[:4]
    codec: str | None = None
    if head.startswith((b"\x00\x00\xfe\xff", b"\xff\xfe\x00\x00")) or head in (
        b"\x00\x00\x00<",
        b"<\x00\x00\x00",
    ):
        codec = "utf-32"
        if not head.startswith((b"\x00\x00\xfe\xff", b"\xff\xfe\x00\x00")):
            codec = "utf-32-be" if head[0] == 0 else "utf-32-le"
    elif head.startswith((b"\xfe\xff", b"\xff\xfe")):
        codec = "utf-16"
    elif head.startswith((b"\x00<", b"<\x00")):
        codec = "utf-16-be" if head[0] == 0 else "utf-16-le"
    if codec is None:
        return data
    return data.decode(codec, errors="replace").encode("utf-8")


def _find_doctype(data: bytes) -> int | None:
    """The offset of ``<!DOCTYPE`` in the prolog, or ``None``.

    A DOCTYPE can only stand before the root element, after optional whitespace, the XML
    declaration, PIs and comments; anywhere else the parser rejects the document anyway.
    """
    pos = 3 if data.startswith(b"\xef\xbb\xbf") else 0
    end = len(data)
    while pos < end:
        space = _WHITESPACE.match(data, pos)
        if space is not None:
            pos = space.end()
            continue
        if data.startswith(b"<?", pos):
            close = data.find(b"?>", pos + 2)
            if close < 0:
                return None
            pos = close + 2
        elif data.startswith(b"<!--", pos):
            close = data.find(b"-->", pos + 4)
            if close < 0:
                return None
            pos = close + 3
        elif data.startswith(b"<!DOCTYPE", pos):
            return pos
        else:
            return None
    return None


def _start_tag_lines(data: bytes) -> list[int]:
    """The 1-based line of every start tag's ``<``, in document order.

    lxml's ``sourceline`` is not that: libxml2 records the line of a start tag's closing
    ``>`` (a multi-line start tag is reported at its last line; BT.CPP's tinyxml2 and users
    mean its first), and past line 65535 its 16-bit counter is off by one. The document has
    parsed, so every ``<`` outside comments, CDATA sections and PIs starts markup (``<`` is
    allowed neither in text nor in attribute values), and start tags come in the order of
    ``root.iter()``.
    """
    lines: list[int] = []
    pos = 0
    line = 1
    count = data.count
    for match in _START_TAG.finditer(data):
        if match.lastindex is None:
            continue  # a comment, CDATA section or PI
        start = match.start()
        line += count(b"\n", pos, start)
        pos = start
        lines.append(line)
    return lines


def _mask_bare_ampersands(data: bytes) -> bytes | None:
    """*data* with every bare ``&`` replaced by DEL, or ``None`` when there is none (or the
    document has a DEL of its own, which the swap back could not tell apart)."""
    if b"&" not in data or _DEL in data or _DEL_REFERENCE.search(data):
        return None
    positions = [m.start(1) for m in _BARE_AMPERSAND.finditer(data) if m.lastindex == 1]
    if not positions:
        return None
    masked = bytearray(data)
    for position in positions:
        masked[position] = 0x7F
    return bytes(masked)


def _unmask_ampersands(root: etree._Element) -> None:
    """Swap DEL back to ``&`` in every attribute value and text of the parsed document."""
    for element in root.iter():
        for key, value in element.items():
            text = str(value)
            if "\x7f" in text:
                element.set(key, text.replace("\x7f", "&"))
        if element.text and "\x7f" in element.text:
            element.text = element.text.replace("\x7f", "&")
        if element.tail and "\x7f" in element.tail:
            element.tail = element.tail.replace("\x7f", "&")


def _source_excerpt(data: bytes, line: int, column: int | None) -> str:
    """The offending source line (at most 200 characters) and a caret, for syntax errors."""
    lines = _ascii_view(data).split(b"\n")
    if not 1 <= line <= len(lines):
        return ""
    text = lines[line - 1].decode("utf-8", errors="replace").rstrip("\r")
    col = (column or 1) - 1
    if len(text) > 200:
        start = max(0, col - 100)
        text = text[start : start + 200]
        col -= start
    if not text.strip():
        return ""
    caret = f"\n    {' ' * max(0, min(col, len(text)))}^" if column else ""
    return f"\n    {text}{caret}"


# --------------------------------------------------------------------------------------------
# One document


@dataclass(slots=True)
class _Source:
    """A document to read: its bytes and how to name and locate it."""

    data: bytes
    filename: str | None  # as shown in messages
    display_dir: str  # prefix for the display names of its includes ("" = none)
    directory: str  # absolute directory its relative includes are resolved against
    real: str | None  # resolved path of the file, for cycle detection (None for text)
    from_text: bool = False  # a str was given: parse as UTF-8 whatever the declaration says


@dataclass(slots=True)
class _Include:
    path: str
    line: int


@dataclass(slots=True)
class _PendingTree:
    tree_id: str | None  # None: generate BehaviorTree_<n> when the tree is registered
    root: NodeElement
    line: int


@dataclass(slots=True)
class _Parsed:
    """One document after its own checks, before its includes are read."""

    source: _Source
    line: int
    btcpp_format: str | None
    main_tree: str | None
    includes: list[_Include] = field(default_factory=list)
    trees: list[_PendingTree] = field(default_factory=list)
    models: list[NodeModel] = field(default_factory=list)
    warnings: list[LoadWarning] = field(default_factory=list)


@dataclass(slots=True)
class _Frame:
    """A document on the include stack, with the next of its includes to read."""

    parsed: _Parsed
    site: str | None  # 'File "a.xml", line 3' where it was included (None for the top)
    next_include: int = 0


#: What the pre-order visit of a node element found, completed in post-order: its tag,
#: node ID, explicit form, SubTree ID, attributes (without ``ID``), line and child count.
_NodeHeader: TypeAlias = tuple[str, str, bool, "str | None", tuple[tuple[str, str], ...], int, int]


class _Reader:
    """One read: the limits, the counters shared by all documents, and the include walk."""

    def __init__(self, limits: ReaderLimits, include_root: str) -> None:
        self.limits = limits
        self.include_root = os.path.realpath(include_root)
        self.element_count = 0
        self.generated_ids = 0  # BT.CPP's per-parser suffix counter for ID-less trees
        self.loaded: set[str] = set()
        self.included_files: list[str] = []
        # Model names already found valid: a tree repeats the same few tags many times.
        self.valid_names: set[str] = set()

    # -- parsing ---------------------------------------------------------------------------

    def parse(self, source: _Source) -> _Parsed:
        data = source.data
        filename = source.filename
        limits = self.limits
        if len(data) > limits.max_bytes:
            raise XMLError(
                f"The XML is too large: {len(data)} bytes (limit: {limits.max_bytes} bytes)",
                filename=filename,
            )
        view = _ascii_view(data)
        doctype_at = _find_doctype(view)
        if doctype_at is not None:
            self._refuse_dtd(filename, view.count(b"\n", 0, doctype_at) + 1)

        parser = etree.XMLParser(
            encoding="utf-8" if source.from_text else None,
            resolve_entities=False,
            no_network=True,
            load_dtd=False,
            dtd_validation=False,
            huge_tree=True,
            remove_comments=True,
            remove_pis=True,
        )
        # Only ASCII-compatible documents (the view is the data itself) are masked.
        masked = _mask_bare_ampersands(data) if view is data else None
        try:
            root = etree.fromstring(masked if masked is not None else data, parser)
        except etree.XMLSyntaxError as exc:
            raise self._syntax_error(exc, data, filename) from None
        except (etree.LxmlError, ValueError, LookupError) as exc:
            raise XMLError(f"Error parsing the XML: {exc}", filename=filename) from None
        if not isinstance(root, etree._Element):
            raise XMLError("Error parsing the XML: no root element", filename=filename)
        docinfo = root.getroottree().docinfo
        if getattr(docinfo, "doctype", "") or docinfo.internalDTD is not None:
            # Belt and braces: the prolog scan above should have refused it already.
            self._refuse_dtd(filename, None)
        if masked is not None:
            _unmask_ampersands(root)

        lines = self._count_and_locate(root, view, filename)
        return self._read_document(root, source, lines)

    @staticmethod
    def _refuse_dtd(filename: str | None, line: int | None) -> None:
        raise XMLError(
            "DTDs and entity declarations are not allowed (<!DOCTYPE ...> found); "
            "remove the DOCTYPE",
            filename=filename,
            line=line,
        )

    @staticmethod
    def _syntax_error(exc: etree.XMLSyntaxError, data: bytes, filename: str | None) -> XMLError:
        message = _LXML_LOCATION_SUFFIX.sub("", str(exc.msg or exc))
        line, column = exc.position
        if "Excessive depth in document" in message:
            return XMLError(
                f"Maximum XML nesting depth exceeded (limit: {_PARSER_DEPTH_LIMIT} nested "
                "XML elements, the XML parser's own limit). The XML is too deeply nested.",
                filename=filename,
                line=line or None,
            )
        excerpt = _source_excerpt(data, line, column) if line else ""
        return XMLError(
            f"Error parsing the XML: {message}{excerpt}",
            filename=filename,
            line=line or None,
            column=column or None,
        )

    def _count_and_locate(
        self, root: etree._Element, view: bytes, filename: str | None
    ) -> dict[etree._Element, int]:
        """Count the elements against the limit; return the start-tag lines that differ
        from lxml's ``sourceline`` (see ``_start_tag_lines``)."""
        count = 0
        overrides: dict[etree._Element, int] = {}
        if b"\n" in view:
            starts = _start_tag_lines(view)
            known = len(starts)
            for element in root.iter():
                if count < known and _sourceline(element) != starts[count]:
                    overrides[element] = starts[count]
                count += 1
            if count != known:  # cannot happen for a parsed document; trust lxml then
                overrides.clear()
        else:
            count = sum(1 for _ in root.iter())
        self.element_count += count
        if self.element_count > self.limits.max_elements:
            raise XMLError(
                f"Too many XML elements: {self.element_count} (limit: {self.limits.max_elements})",
                filename=filename,
            )
        return overrides

    # -- one document's structure ----------------------------------------------------------

    def _read_document(
        self, root: etree._Element, source: _Source, lines: dict[etree._Element, int]
    ) -> _Parsed:
        filename = source.filename

        def line_of(element: etree._Element) -> int:
            found = lines.get(element)
            return found if found is not None else _sourceline(element)

        root_line = line_of(root)
        if _written_name(root) != _ROOT_TAG:
            raise XMLError(
                f"The XML must have a root node called <root> (found <{_written_name(root)}>)",
                filename=filename,
                line=root_line,
            )
        btcpp_format = root.get(_FORMAT_ATTR)
        parsed = _Parsed(
            source=source,
            line=root_line,
            btcpp_format=btcpp_format,
            main_tree=root.get(_MAIN_TREE_ATTR),
        )
        if btcpp_format is None:
            parsed.warnings.append(
                LoadWarning(_MISSING_FORMAT_WARNING, filename=filename, line=root_line)
            )
        elif btcpp_format != _SUPPORTED_FORMAT:
            raise XMLError(
                f'Unsupported BTCPP_format="{btcpp_format}": aiobt reads only format '
                f'"{_SUPPORTED_FORMAT}" (BehaviorTree.CPP 4.x)',
                filename=filename,
                line=root_line,
            )

        top = _child_elements(root)
        names = [_written_name(element) for element in top]
        models = [element for element, name in zip(top, names, strict=True) if name == _MODELS_TAG]
        if len(models) > 1:
            raise XMLError(
                "Only a single node <TreeNodesModel> is supported",
                filename=filename,
                line=line_of(models[1]),
            )
        if models:
            # BT.CPP VerifyXML: with a model section, top-level node-family elements need ID.
            for element, name in zip(top, names, strict=True):
                if (name in EXPLICIT_TAGS or name == SUBTREE_TAG) and not element.get("ID"):
                    raise XMLError(
                        f"The attribute [ID] is mandatory in <{name}>",
                        filename=filename,
                        line=line_of(element),
                    )

        for element, name in zip(top, names, strict=True):
            line = line_of(element)
            if name == _INCLUDE_TAG:
                parsed.includes.append(self._read_include(element, filename, line))
            elif name == _TREE_TAG:
                tree = self._read_tree(element, filename, line, len(top) > 1, line_of)
                if tree.tree_id is not None and " " in tree.tree_id:
                    parsed.warnings.append(
                        LoadWarning(
                            _SPACED_TREE_ID.format(tree.tree_id), filename=filename, line=line
                        )
                    )
                parsed.trees.append(tree)
            elif name == _MODELS_TAG:
                parsed.models.extend(self._read_models(element, filename, line_of))
            else:
                parsed.warnings.append(
                    LoadWarning(
                        f"ignoring <{name}>: only <include>, <BehaviorTree> and "
                        "<TreeNodesModel> are read under <root>",
                        filename=filename,
                        line=line,
                    )
                )
        return parsed

    @staticmethod
    def _read_include(element: etree._Element, filename: str | None, line: int) -> _Include:
        path = element.get("path")
        if path is None:
            raise XMLError(
                "Invalid <include> tag: missing 'path' attribute", filename=filename, line=line
            )
        if element.get("ros_pkg") is not None:
            raise XMLError(
                "Using attribute [ros_pkg] in <include>, but aiobt has no ROS support; "
                "use a path relative to the including file",
                filename=filename,
                line=line,
            )
        if not path.strip():
            raise XMLError(
                "Invalid <include> tag: empty 'path' attribute", filename=filename, line=line
            )
        return _Include(path=path, line=line)

    def _read_tree(
        self,
        element: etree._Element,
        filename: str | None,
        line: int,
        has_siblings: bool,
        line_of: _LineOf,
    ) -> _PendingTree:
        tree_id = element.get("ID") or None
        if tree_id is None:
            if has_siblings:
                raise XMLError(
                    "The tag <BehaviorTree> must have the attribute [ID]",
                    filename=filename,
                    line=line,
                )
        else:
            _check_model_name(tree_id, filename, line, tree_id=True)
        children = _child_elements(element)
        if len(children) != 1:
            raise XMLError(
                f"The tag <BehaviorTree> with ID '{tree_id or ''}' must have exactly 1 child "
                f"(found {len(children)})",
                filename=filename,
                line=line,
            )
        root = self._read_nodes(children[0], filename, line_of)
        return _PendingTree(tree_id=tree_id, root=root, line=line)

    def _read_nodes(
        self, top: etree._Element, filename: str | None, line_of: _LineOf
    ) -> NodeElement:
        """Build the NodeElement tree under ``<BehaviorTree>``.

        Iterative on purpose: an explicit stack visits each element twice, checking it in
        pre-order (so the first error in document order is reported) and building it in
        post-order (its children are then complete, on top of ``built``). No recursion means
        no ``RecursionError``, whatever the nesting the parser let through. The hottest loop
        of reading a text: an element's header is a plain tuple (see ``_node_header``).
        """
        built: list[NodeElement] = []
        stack: list[tuple[etree._Element, int, _NodeHeader | None]] = [(top, 1, None)]
        pop = stack.pop
        push = stack.append
        node_header = self._node_header
        while stack:
            element, depth, header = pop()
            if header is None:
                children = list(element)
                for child in children:
                    kind: object = child.tag
                    if not isinstance(kind, str):  # see _child_elements
                        children = _child_elements(element)
                        break
                push((element, depth, node_header(element, children, depth, filename, line_of)))
                children.reverse()
                depth += 1
                for child in children:
                    push((child, depth, None))
                continue
            tag, node_id, explicit, subtree_id, attributes, line, count = header
            if count:
                kids = tuple(built[-count:])
                del built[-count:]
            else:
                kids = ()
            built.append(
                NodeElement(tag, node_id, explicit, subtree_id, attributes, kids, filename, line)
            )
        return built[0]

    def _node_header(
        self,
        element: etree._Element,
        children: list[etree._Element],
        depth: int,
        filename: str | None,
        line_of: _LineOf,
    ) -> _NodeHeader:
        line = line_of(element)
        limit = self.limits.max_depth
        if depth > limit:
            raise XMLError(
                f"Maximum XML nesting depth exceeded (limit: {limit}). "
                "The XML is too deeply nested.",
                filename=filename,
                line=line,
            )
        tag = element.tag
        if tag[:1] == "{":
            tag = _written_name(element)
        attributes: list[tuple[str, str]] = element.items()  # type: ignore[assignment]
        id_value: str | None = None
        named = False
        for key, value in attributes:
            if key[:1] == "{":
                attributes = _written_attributes(element)
                id_value = next((value for key, value in attributes if key == "ID"), None)
                named = any(key == "name" for key, _ in attributes)
                break
            if key == "ID":
                if id_value is None:
                    id_value = value
            elif key == "name":
                named = True
        subtree_id: str | None = None
        if tag == SUBTREE_TAG:
            if not id_value:
                raise XMLError(
                    "The tag <SubTree> must have the attribute [ID]",
                    filename=filename,
                    line=line,
                )
            if children:
                raise XMLError(
                    f"<SubTree> with ID '{id_value}' should not have any child",
                    filename=filename,
                    line=line,
                )
            if id_value not in self.valid_names:
                _check_model_name(id_value, filename, line, tree_id=True)
                self.valid_names.add(id_value)
            node_id, explicit, subtree_id = SUBTREE_TAG, False, id_value
        elif tag in EXPLICIT_TAGS:
            if not id_value:
                raise XMLError(
                    f"The tag <{tag}> must have the attribute [ID]",
                    filename=filename,
                    line=line,
                )
            node_id, explicit = id_value, True
        else:
            if tag not in self.valid_names:
                _check_model_name(tag, filename, line)
                self.valid_names.add(tag)
            if id_value is not None:
                raise XMLError(
                    f'Attribute [ID] is not allowed in <{tag}> (found ID="{id_value}"); '
                    f'write <{tag}> alone, or <Action ID="{id_value}">',
                    filename=filename,
                    line=line,
                )
            node_id, explicit = tag, False
        if named:
            for key, value in attributes:
                if key == "name":
                    _check_instance_name(value, filename, line)
        if id_value is None:
            kept = tuple(attributes)
        else:
            kept = tuple((key, value) for key, value in attributes if key != "ID")
        return (tag, node_id, explicit, subtree_id, kept, line, len(children))

    @staticmethod
    def _read_models(
        element: etree._Element, filename: str | None, line_of: _LineOf
    ) -> list[NodeModel]:
        """The entries of ``<TreeNodesModel>``.

        As in BT.CPP, only ``SubTree`` entries are checked (they need ``ID``, their ports a
        valid ``name``); other entries without ``ID``, ports without ``name`` and unknown
        child elements are skipped: they are for Groot.
        """
        result: list[NodeModel] = []
        for entry in _child_elements(element):
            kind = _written_name(entry)
            is_subtree = kind == SUBTREE_TAG
            if not is_subtree and kind not in EXPLICIT_TAGS:
                continue
            line = line_of(entry)
            node_id = entry.get("ID")
            if not node_id:
                if is_subtree:
                    raise XMLError(
                        "Missing attribute 'ID' in SubTree element within TreeNodesModel",
                        filename=filename,
                        line=line,
                    )
                continue
            ports: list[PortModel] = []
            description: str | None = None
            for item in _child_elements(entry):
                item_name = _written_name(item)
                if item_name == "description":
                    description = (item.text or "").strip() or None
                    continue
                direction = _PORT_DIRECTIONS.get(item_name)
                if direction is None:
                    continue
                item_line = line_of(item)
                port_name = item.get("name")
                if port_name is None:
                    if is_subtree:
                        raise XMLError(
                            f"Missing attribute [name] in <{item_name}> of the SubTree model "
                            f"'{node_id}'",
                            filename=filename,
                            line=item_line,
                        )
                    continue
                if is_subtree:
                    _check_port_name(port_name, filename, item_line)
                port_description = item.get("description")
                if port_description is None:
                    port_description = (item.text or "").strip() or None
                ports.append(
                    PortModel(
                        name=port_name,
                        direction=direction,
                        default=item.get("default"),
                        description=port_description,
                        type_name=item.get("type"),
                        line=item_line,
                    )
                )
            result.append(
                NodeModel(
                    kind=kind,
                    node_id=node_id,
                    ports=tuple(ports),
                    description=description,
                    filename=filename,
                    line=line,
                )
            )
        return result

    # -- includes and the whole read -------------------------------------------------------

    def run(self, top: _Source) -> Document:
        """Read *top* and, depth-first in document order, everything it includes.

        Iterative: an explicit stack of documents, each with the index of its next include.
        A document's trees are registered when it is popped, i.e. after all its includes, so
        the load order is BT.CPP's (includes first, then the including document's trees).
        """
        first = self.parse(top)
        if top.real is not None:
            self.loaded.add(top.real)
        stack: list[_Frame] = [_Frame(parsed=first, site=None)]
        trees: dict[str, TreeDefinition] = {}
        models: list[NodeModel] = []
        warnings: list[LoadWarning] = []
        while stack:
            frame = stack[-1]
            parsed = frame.parsed
            if frame.next_include < len(parsed.includes):
                include = parsed.includes[frame.next_include]
                frame.next_include += 1
                child = self._open_include(stack, include)
                if child is None:
                    continue  # already loaded through another include (a diamond)
                site = _where(parsed.source.filename, include.line)
                try:
                    child_parsed = self.parse(child)
                except XMLError as exc:
                    raise self._with_include_chain(exc, stack, site) from None
                stack.append(_Frame(parsed=child_parsed, site=site))
                continue
            stack.pop()
            self._register_trees(parsed, trees)
            models.extend(parsed.models)
            warnings.extend(parsed.warnings)
        return Document(
            trees=tuple(trees.values()),
            main_tree_to_execute=first.main_tree,
            node_models=tuple(models),
            filename=top.filename,
            line=first.line,
            btcpp_format=first.btcpp_format,
            warnings=tuple(warnings),
            included_files=tuple(self.included_files),
        )

    def _register_trees(self, parsed: _Parsed, trees: dict[str, TreeDefinition]) -> None:
        filename = parsed.source.filename
        for pending in parsed.trees:
            generated = pending.tree_id is None
            if pending.tree_id is None:
                tree_id = f"BehaviorTree_{self.generated_ids}"
                self.generated_ids += 1
            else:
                tree_id = pending.tree_id
            earlier = trees.get(tree_id)
            if earlier is not None:
                raise XMLError(
                    f"Duplicate BehaviorTree ID '{tree_id}': already defined at {earlier.location}",
                    filename=filename,
                    line=pending.line,
                )
            trees[tree_id] = TreeDefinition(
                tree_id=tree_id,
                root=pending.root,
                filename=filename,
                line=pending.line,
                generated_id=generated,
            )

    @staticmethod
    def _with_include_chain(exc: XMLError, stack: list[_Frame], site: str) -> XMLError:
        sites = [site] + [frame.site for frame in reversed(stack) if frame.site is not None]
        chain = "; ".join(f"included from {where}" for where in sites)
        return XMLError(
            f"{exc.message} ({chain})", filename=exc.filename, line=exc.line, column=exc.column
        )

    def _open_include(self, stack: list[_Frame], include: _Include) -> _Source | None:
        """Resolve, check and read one ``<include>``; ``None`` if already loaded."""
        including = stack[-1].parsed.source
        filename = including.filename
        line = include.line
        path = include.path
        limits = self.limits

        def fail(message: str) -> XMLError:
            return XMLError(message, filename=filename, line=line)

        quoted = f'<include path="{path}">'
        if os.path.isabs(path):
            if not limits.allow_absolute_includes:
                raise fail(
                    f"Absolute paths are not allowed in {quoted} "
                    "(ReaderLimits.allow_absolute_includes is off); use a relative path"
                )
            joined = path
            display = os.path.normpath(path)
        else:
            joined = os.path.join(including.directory, path)
            display = os.path.normpath(
                os.path.join(including.display_dir, path) if including.display_dir else path
            )
        try:
            real = os.path.realpath(joined)
        except (OSError, ValueError) as exc:
            raise fail(f"Cannot resolve {quoted}: {exc}") from None
        root = self.include_root
        try:
            inside = os.path.commonpath([root, real]) == root
        except ValueError:  # e.g. different drives on Windows
            inside = False
        if not inside:
            raise fail(
                f'{quoted} resolves to "{real}", outside the include root "{root}" '
                "(see ReaderLimits.include_root)"
            )

        chain = [frame.parsed.source for frame in stack]
        if any(source.real == real for source in chain):
            names = [source.filename or "<text>" for source in chain] + [display]
            raise fail(f"Include cycle: {' -> '.join(names)}")
        if len(stack) > limits.max_include_depth:
            raise fail(f"Too many nested includes (limit: {limits.max_include_depth}) at {quoted}")
        if real in self.loaded:
            return None

        data = _read_bounded(real, limits.max_bytes, fail, f"the file included by {quoted}")
        self.loaded.add(real)
        self.included_files.append(display)
        return _Source(
            data=data,
            filename=display,
            display_dir=os.path.dirname(display),
            # Not normalised, like BT.CPP: "link/../x" is left for the OS to resolve.
            directory=os.path.dirname(joined),
            real=real,
        )


def _read_bounded(
    path: str,
    max_bytes: int,
    fail: Callable[[str], XMLError],
    what: str,
) -> bytes:
    """Read a regular file of at most *max_bytes*; errors become ``fail(message)``."""
    try:
        # O_NONBLOCK: opening a FIFO for reading must not wait for a writer; the file type is
        # checked on the open descriptor (no race with a swapped path) before reading.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        with open(fd, "rb") as handle:
            info = os.fstat(handle.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise fail(f"Cannot read {what}: {path} is not a regular file")
            if info.st_size > max_bytes:
                raise fail(
                    f"Cannot read {what}: the XML is too large: {info.st_size} bytes "
                    f"(limit: {max_bytes} bytes)"
                )
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise fail(f"Cannot read {what}: {exc.strerror or exc}") from None
    except ValueError as exc:  # e.g. an embedded NUL in the path
        raise fail(f"Cannot read {what}: {exc}") from None
    if len(data) > max_bytes:
        raise fail(f"Cannot read {what}: the XML is too large (limit: {max_bytes} bytes)")
    return data


# --------------------------------------------------------------------------------------------
# Public entry points


def read_text(
    xml: str | bytes,
    *,
    filename: str | None = None,
    base_dir: str | os.PathLike[str] | None = None,
    limits: ReaderLimits = DEFAULT_LIMITS,
) -> Document:
    """Read a BT.CPP 4 XML document given as text, with everything it includes.

    Args:
        xml: the document. A ``str`` is parsed as the text it is (any ``encoding`` in its
            XML declaration is ignored); ``bytes`` are decoded as the document declares
            (UTF-8 by default).
        filename: the name shown in error messages and kept in the model; nothing is read
            from it.
        base_dir: the directory relative ``<include path>`` are resolved against; default:
            the current working directory (BT.CPP's rule for text).
        limits: see :class:`ReaderLimits`; the include root defaults to *base_dir*.

    Returns:
        The :class:`~aiobt.xml.model.Document`.

    Raises:
        XMLError: the XML is malformed, too large or too deep, has a DTD, breaks a structural
            rule, or an include cannot be read or is not allowed. The error names the file
            (when known) and the line.
    """
    if isinstance(xml, str):
        if len(xml) > limits.max_bytes:  # every character is at least one byte
            raise XMLError(
                f"The XML is too large: more than {limits.max_bytes} bytes "
                f"(limit: {limits.max_bytes} bytes)",
                filename=filename,
            )
        try:
            data = xml.encode("utf-8")
        except UnicodeEncodeError as exc:
            raise XMLError(
                f"The XML text is not valid Unicode: {exc.reason} at offset {exc.start}",
                filename=filename,
            ) from None
        from_text = True
    else:
        data = bytes(xml)
        from_text = False
    directory = os.path.abspath(base_dir if base_dir is not None else os.getcwd())
    source = _Source(
        data=data,
        filename=filename,
        display_dir=os.fspath(base_dir) if base_dir is not None else "",
        directory=directory,
        real=None,
        from_text=from_text,
    )
    root = limits.include_root if limits.include_root is not None else directory
    return _Reader(limits, os.fspath(root)).run(source)


def read_file(path: str | os.PathLike[str], *, limits: ReaderLimits = DEFAULT_LIMITS) -> Document:
    """Read a BT.CPP 4 XML file, with everything it includes.

    Args:
        path: the file. Its relative ``<include path>`` are resolved against its directory,
            which is also the default include root.
        limits: see :class:`ReaderLimits`.

    Returns:
        The :class:`~aiobt.xml.model.Document`; ``filename`` fields hold *path* as given and
        the include paths joined to it.

    Raises:
        XMLError: as :func:`read_text`, and when the file cannot be read.
    """
    filename = os.fspath(path)

    def fail(message: str) -> XMLError:
        return XMLError(message, filename=filename)

    data = _read_bounded(filename, limits.max_bytes, fail, "the XML file")
    directory = os.path.dirname(os.path.abspath(filename))
    source = _Source(
        data=data,
        filename=filename,
        display_dir=os.path.dirname(filename),
        directory=directory,
        real=os.path.realpath(filename),
    )
    root = limits.include_root if limits.include_root is not None else directory
    return _Reader(limits, os.fspath(root)).run(source)
