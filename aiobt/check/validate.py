"""Loads tree files the way the factory does and reports every error, each located by file,
line and column (``aiobt validate``).

The factory stops at the first error; here each element is checked alone
(:func:`aiobt.xml.builder.check_element_alone`), so a file with three unknown IDs gives three
errors, and each tree without such errors is then created whole, which finds what needs the
whole tree (type clashes between ports, SubTree recursion).
"""

from __future__ import annotations

__all__ = ("LoadedFile", "Setup", "load_file", "validate_file")

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

from ..errors import (
    LogicError,
    PortError,
    RegistrationError,
    ScriptSyntaxError,
    UnknownNodeError,
    XMLError,
)
from ..factory import BehaviorTreeFactory
from ..xml.builder import check_element_alone, check_tree_id
from ..xml.model import Document, NodeElement
from ..xml.reader import read_file
from .diagnostics import Diagnostic
from .locate import Position, SourceIndex
from .models import register_models

#: Registers the user's nodes on a new factory (what ``--nodes module:function`` names).
Setup = Callable[[BehaviorTreeFactory], object]

_LOCATION: Final = re.compile(
    r'^File "(?P<file>[^"]*)", line (?P<line>\d+)(?:, column \d+)?(?:, |: )'
)
_NO_NODES_HINT: Final = "; no --nodes module was given and no <TreeNodesModel> entry declares it"


def _code(error: Exception) -> str:
    if isinstance(error, UnknownNodeError):
        return "unknown-node"
    if isinstance(error, ScriptSyntaxError):
        return "script-syntax"
    if isinstance(error, PortError):
        return "port"
    if isinstance(error, RegistrationError):
        return "registration"
    if isinstance(error, XMLError):
        return "xml"
    return "tree"


def _first_line(text: str) -> str:
    return text.split("\n", 1)[0]


def _message(error: Exception) -> str:
    """The error's text without the location it starts with (the diagnostic shows it)."""
    if isinstance(error, XMLError):
        return _first_line(error.message)
    if isinstance(error, ScriptSyntaxError):
        return error.detail
    text = _first_line(str(error))
    match = _LOCATION.match(text)
    return text[match.end() :] if match else text


@dataclass
class LoadedFile:
    """A file read and checked: its document (``None`` when it did not parse), the factory
    its trees are registered on, and what was found."""

    path: str
    document: Document | None
    factory: BehaviorTreeFactory
    index: SourceIndex
    diagnostics: list[Diagnostic] = field(default_factory=list)
    #: The trees that were created without error.
    valid_trees: list[str] = field(default_factory=list)

    def add(self, position: Position, filename: str, error: Exception, hint: str = "") -> None:
        self.diagnostics.append(
            Diagnostic(
                filename,
                position.line or None,
                position.column,
                "error",
                _code(error),
                _message(error) + hint,
                position.source,
            )
        )


class _Checker:
    def __init__(self, loaded: LoadedFile, hint: str) -> None:
        self.loaded = loaded
        self.hint = hint
        self.elements: dict[tuple[str | None, int], NodeElement] = {}

    def element_error(self, element: NodeElement, error: LogicError) -> None:
        index = self.loaded.index
        hint = self.hint if isinstance(error, UnknownNodeError) else ""
        if isinstance(error, ScriptSyntaxError):
            position = next(
                (
                    index.attribute(element, name, error.pos)
                    for name, value in element.attributes
                    if value == error.script
                ),
                index.element(element),
            )
            attribute = next(
                (name for name, value in element.attributes if value == error.script), None
            )
            if attribute is not None:
                hint = f' (in {element.describe()} {attribute}="{error.script}")'
        elif isinstance(error, XMLError) and error.line not in (None, element.line):
            position = index.line(error.filename or element.filename or "", error.line)
        else:
            names = [name for name, _ in element.attributes]
            position = index.first_attribute_named(element, names, str(error))
        self.loaded.add(position, element.filename or self.loaded.path, error, hint)

    def tree_error(self, error: LogicError) -> None:
        """An error of a whole-tree creation: placed at the element its message names."""
        filename = getattr(error, "filename", None)
        line = getattr(error, "line", None)
        if line is None:
            match = _LOCATION.match(str(error))
            if match:
                filename, line = match["file"], int(match["line"])
        element = self.elements.get((filename, line)) if line is not None else None
        if element is not None:
            self.element_error(element, error)
            return
        position = self.loaded.index.line(filename or self.loaded.path, line)
        self.loaded.add(position, filename or self.loaded.path, error)


def load_file(
    path: str | Path, setup: Setup | None = None, factory: BehaviorTreeFactory | None = None
) -> LoadedFile:
    """Read ``path``, register its trees and check everything in them.

    Args:
        path: the XML file.
        setup: registers the user's nodes on the new factory; without it, the entries of the
            files' ``<TreeNodesModel>`` are registered instead (see :mod:`aiobt.check.models`).
        factory: the factory to use instead of a new one (``setup`` is then not called).

    Returns:
        The :class:`LoadedFile`; its ``diagnostics`` are empty when every tree loads.
    """
    filename = str(path)
    if factory is None:
        factory = BehaviorTreeFactory()
        if setup is not None:
            setup(factory)
    index = SourceIndex()
    try:
        document = read_file(filename, limits=factory.reader_limits)
    except XMLError as error:
        loaded = LoadedFile(filename, None, factory, index)
        where = error.filename or filename
        loaded.add(index.line(where, error.line, error.column), where, error)
        return loaded
    loaded = LoadedFile(filename, document, factory, index)
    hint = ""
    if setup is None:
        register_models(factory, [document])
        hint = _NO_NODES_HINT
    index.add_document(document)
    factory._add_document(document, check=False)
    checker = _Checker(loaded, hint)
    for warning in document.warnings:
        where = warning.filename or filename
        position = index.line(where, warning.line)
        loaded.diagnostics.append(
            Diagnostic(
                where,
                position.line or None,
                None,
                "warning",
                "xml",
                warning.message,
                position.source,
            )
        )
    _check_trees(loaded, checker)
    return loaded


def _check_trees(loaded: LoadedFile, checker: _Checker) -> None:
    document = loaded.document
    assert document is not None
    factory = loaded.factory
    index = loaded.index
    failed: set[str] = set()
    for definition in document.trees:
        try:
            check_tree_id(factory, definition)
        except XMLError as error:
            where = definition.filename or loaded.path
            loaded.add(index.tag(where, definition.line, "BehaviorTree"), where, error)
            failed.add(definition.tree_id)
        for element in definition.root.iter_nodes():
            checker.elements.setdefault((element.filename, element.line), element)
            try:
                check_element_alone(factory, element, definition.tree_id)
            except LogicError as error:
                checker.element_error(element, error)
                failed.add(definition.tree_id)
    main = document.main_tree_to_execute
    if main is not None and factory.tree_definition(main) is None:
        missing = LogicError(
            f"main_tree_to_execute names the tree '{main}', which is not defined "
            f"(the trees: {', '.join(document.tree_ids) or 'none'})"
        )
        where = document.filename or loaded.path
        loaded.add(index.tag(where, document.line, "root"), where, missing)
    for definition in document.trees:
        if definition.tree_id in failed:
            continue
        try:
            factory.create_tree(definition.tree_id)
        except LogicError as error:
            checker.tree_error(error)
        else:
            loaded.valid_trees.append(definition.tree_id)


def validate_file(path: str | Path, setup: Setup | None = None) -> list[Diagnostic]:
    """Every error (and reader warning) of a tree file, in file order.

    Args:
        path: the XML file.
        setup: registers the user's nodes (see :func:`load_file`).
    """
    return sorted(load_file(path, setup).diagnostics, key=lambda d: d.sort_key)
