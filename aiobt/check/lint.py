"""What loads but is likely wrong (``aiobt lint``): each rule a function over the document.

Rules (their codes):

* ``assignment-in-precondition``: ``_skipIf="x = 1"`` assigns instead of comparing; a
  pre-condition should only test.
* ``unwritten-key``: an input port reads ``{key}`` that nothing in the tree writes (no output
  port, script, SubTree remapping or ``<TreeNodesModel>`` SubTree port): unless the
  application sets it before the run, the read fails. A SubTree's remapping counts as a read
  when its ``<TreeNodesModel>`` entry declares the port an ``input_port``, else as a write.
* ``unreachable-child``: the children after an ``AlwaysSuccess`` / ``ForceSuccess`` of a
  Fallback (after an ``AlwaysFailure`` / ``ForceFailure`` of a Sequence) never run.
* ``unused-model``: a ``<TreeNodesModel>`` entry that no tree of the file uses.
* ``undeclared-subtree-port``: a ``<SubTree>`` passes a port its ``<TreeNodesModel>`` entry
  does not declare, or, without an entry, a key the subtree never uses.
"""

from __future__ import annotations

__all__ = ("RULES", "lint_file", "lint_loaded")

from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

from ..errors import ScriptSyntaxError
from ..ports import PortDirection, blackboard_key, is_valid_port_name
from ..script import parse_script
from ..script.nodes import Assign, Name, iter_nodes
from ..xml.builder import CONDITION_ATTRIBUTES
from ..xml.model import SUBTREE_TAG, Document, NodeElement, TreeDefinition
from .diagnostics import Diagnostic
from .locate import Position
from .validate import LoadedFile, Setup, load_file

_PRECONDITIONS: Final = ("_failureIf", "_successIf", "_skipIf", "_while")
_SCRIPT_PORTS: Final = {"Script": "code", "ScriptCondition": "code"}
_SET_BLACKBOARD: Final = "SetBlackboard"
_OUTPUT_KEY: Final = "output_key"
_AUTOREMAP: Final = "_autoremap"
_TRUE: Final = frozenset({"true", "True", "TRUE", "1"})
_FALLBACKS: Final = frozenset({"Fallback", "ReactiveFallback", "AsyncFallback"})
_SEQUENCES: Final = frozenset(
    {"Sequence", "ReactiveSequence", "SequenceWithMemory", "AsyncSequence"}
)
#: Children that always end in SUCCESS (or FAILURE), unless a pre-condition other than the
#: one that forces that same result is written on them.
_ALWAYS_SUCCEEDS: Final = frozenset({"AlwaysSuccess", "ForceSuccess"})
_ALWAYS_FAILS: Final = frozenset({"AlwaysFailure", "ForceFailure"})


@dataclass
class _Context:
    loaded: LoadedFile
    document: Document
    found: list[Diagnostic] = field(default_factory=list)

    def warn(self, position: Position, filename: str | None, code: str, message: str) -> None:
        self.found.append(
            Diagnostic(
                filename or self.loaded.path,
                position.line or None,
                position.column,
                "warning",
                code,
                message,
                position.source,
            )
        )

    def elements(self) -> Iterator[tuple[TreeDefinition, NodeElement]]:
        for definition in self.document.trees:
            for element in definition.root.iter_nodes():
                yield definition, element

    def ports(self, element: NodeElement) -> Iterator[tuple[str, str, PortDirection | None]]:
        """``(port, value, direction)`` for each port attribute, and the ``{key}`` defaults of
        the ports not written; ``direction`` is ``None`` when the node is not registered."""
        registration = self.loaded.factory.registration(element.node_id)
        manifest = registration.manifest if registration is not None else None
        written = set()
        for name, value in element.attributes:
            if is_valid_port_name(name):
                written.add(name)
                info = manifest.port(name) if manifest is not None else None
                yield name, value, info.direction if info is not None else None
        if manifest is not None and not element.is_subtree:
            for info in manifest.ports:
                if info.name not in written and isinstance(info.default, str):
                    yield info.name, info.default, info.direction


def _parsed(code: str) -> list[object] | None:
    try:
        program = parse_script(code).program
    except ScriptSyntaxError:
        return None  # reported by validate
    return [node for statement in program.statements for node in iter_nodes(statement)]


def _scripts(element: NodeElement) -> Iterator[tuple[str, str]]:
    """``(attribute, code)`` of every script written on the element."""
    code_port = _SCRIPT_PORTS.get(element.node_id)
    for name, value in element.attributes:
        if name in CONDITION_ATTRIBUTES or name == code_port:
            yield name, value


def _assignment_in_precondition(ctx: _Context) -> None:
    for _, element in ctx.elements():
        for name, value in element.attributes:
            if name not in _PRECONDITIONS:
                continue
            for node in _parsed(value) or ():
                if isinstance(node, Assign):
                    target = node.target.key if isinstance(node.target, Name) else "?"
                    hint = " (did you mean '=='?)" if node.op == "=" else ""
                    ctx.warn(
                        ctx.loaded.index.attribute(element, name, node.pos),
                        element.filename,
                        "assignment-in-precondition",
                        f"{element.describe()} {name}=\"{value}\" assigns to '{target}' "
                        f"with '{node.op}': a pre-condition only tests{hint}",
                    )


@dataclass
class _Keys:
    """The keys a tree reads through input ports, and those something may write."""

    reads: list[tuple[NodeElement, str, str]] = field(default_factory=list)
    writes: set[str] = field(default_factory=set)
    everything: bool = False  # autoremap: any key may come from the parent


def _collect_keys(ctx: _Context) -> tuple[dict[str, _Keys], set[str]]:
    per_tree: dict[str, _Keys] = {d.tree_id: _Keys() for d in ctx.document.trees}
    root_writes: set[str] = set()
    for definition, element in ctx.elements():
        keys = per_tree[definition.tree_id]
        for _, code in _scripts(element):
            for node in _parsed(code) or ():
                if isinstance(node, Assign) and isinstance(node.target, Name):
                    keys.writes.add(node.target.key)
        if element.node_id == _SET_BLACKBOARD:
            text = element.get(_OUTPUT_KEY)
            if text is not None:
                keys.writes.add(blackboard_key(_OUTPUT_KEY, text) or text)
        if element.is_subtree:
            _subtree_keys(ctx, element, keys, per_tree)
            continue
        for port, value, direction in ctx.ports(element):
            key = blackboard_key(port, value)
            if key is None:
                continue
            if direction is None or direction is not PortDirection.INPUT:
                keys.writes.add(key)
            if direction is not PortDirection.OUTPUT:
                keys.reads.append((element, port, key))
    for keys in per_tree.values():
        root_writes.update(k for k in keys.writes if k.startswith("@"))
    return per_tree, root_writes


def _subtree_keys(
    ctx: _Context, element: NodeElement, keys: _Keys, per_tree: dict[str, _Keys]
) -> None:
    inner = per_tree.get(element.subtree_id or "")
    autoremap = (element.get(_AUTOREMAP) or "").strip() in _TRUE
    declared = ctx.document.subtree_ports(element.subtree_id or "")
    for name, value in element.attributes:
        if not is_valid_port_name(name):
            continue
        key = blackboard_key(name, value)
        if key is not None:
            port = declared.get(name)
            if port is not None and port.direction == "input":
                keys.reads.append((element, name, key))
            else:  # an output, or undeclared: the subtree may write it back
                keys.writes.add(key)
        if inner is not None:
            inner.writes.add(name)
    if inner is not None:
        if autoremap:
            inner.everything = True
        inner.writes.update(ctx.document.subtree_ports(element.subtree_id or ""))


def _unwritten_key(ctx: _Context) -> None:
    per_tree, root_writes = _collect_keys(ctx)
    subtrees = {e.subtree_id for _, e in ctx.elements() if e.is_subtree}
    for tree_id, keys in per_tree.items():
        if keys.everything:
            continue
        main = tree_id not in subtrees
        for element, port, key in keys.reads:
            if key in keys.writes:
                continue
            if key.startswith("@") and (
                key in root_writes or key[1:] in _main_writes(per_tree, subtrees)
            ):
                continue
            if main and f"@{key}" in root_writes:
                continue
            ctx.warn(
                ctx.loaded.index.attribute(element, port),
                element.filename,
                "unwritten-key",
                f"{element.describe()} reads the key [{key}] through port [{port}], but nothing "
                f"in tree '{tree_id}' writes it (unless the application sets it before the run, "
                "the read fails)",
            )


def _main_writes(per_tree: dict[str, _Keys], subtrees: Collection[str | None]) -> set[str]:
    return {k for tree_id, keys in per_tree.items() if tree_id not in subtrees for k in keys.writes}


def _has_pre_condition(element: NodeElement, allowed: str) -> bool:
    return any(name in _PRECONDITIONS and name != allowed for name, _ in element.attributes)


def _unreachable_child(ctx: _Context) -> None:
    for _, element in ctx.elements():
        if element.node_id in _FALLBACKS:
            stops, allowed, result = _ALWAYS_SUCCEEDS, "_successIf", "succeeds"
        elif element.node_id in _SEQUENCES:
            stops, allowed, result = _ALWAYS_FAILS, "_failureIf", "fails"
        else:
            continue
        for index, child in enumerate(element.children[:-1]):
            if child.node_id in stops and not _has_pre_condition(child, allowed):
                after = element.children[index + 1]
                ctx.warn(
                    ctx.loaded.index.element(after),
                    after.filename,
                    "unreachable-child",
                    f"{after.describe()} never runs: {child.describe()} at line {child.line} "
                    f"always {result}, so the {element.node_id} stops there",
                )
                break


def _unused_model(ctx: _Context) -> None:
    used = {e.node_id for _, e in ctx.elements()}
    called = {e.subtree_id for _, e in ctx.elements() if e.is_subtree}
    for entry in ctx.document.node_models:
        if entry.kind == SUBTREE_TAG:
            if entry.node_id in called:
                continue
            what = f'no <SubTree ID="{entry.node_id}"> refers to it'
        elif entry.node_id in used:
            continue
        else:
            what = "no tree uses it"
        where = entry.filename or ctx.loaded.path
        ctx.warn(
            ctx.loaded.index.tag(where, entry.line, entry.kind),
            where,
            "unused-model",
            f'the <TreeNodesModel> entry <{entry.kind} ID="{entry.node_id}"> is unused: {what}',
        )


def _keys_used(ctx: _Context, tree_id: str) -> set[str] | None:
    """Every key tree ``tree_id`` names (ports, scripts, SubTree remappings), or ``None``
    when it is not defined or passes everything on (autoremap)."""
    definition = ctx.document.tree(tree_id)
    if definition is None:
        return None
    used: set[str] = set()
    for element in definition.root.iter_nodes():
        if element.is_subtree and (element.get(_AUTOREMAP) or "").strip() in _TRUE:
            return None
        for _, code in _scripts(element):
            used.update(n.key.lstrip("@") for n in _parsed(code) or () if isinstance(n, Name))
        if element.node_id == _SET_BLACKBOARD and element.get(_OUTPUT_KEY) is not None:
            text = element.get(_OUTPUT_KEY) or ""
            used.add(blackboard_key(_OUTPUT_KEY, text) or text)
        for port, value, _ in ctx.ports(element):
            key = blackboard_key(port, value)
            if key is not None:
                used.add(key.lstrip("@"))
    return used


def _undeclared_subtree_port(ctx: _Context) -> None:
    for _, element in ctx.elements():
        if not element.is_subtree:
            continue
        subtree_id = element.subtree_id or ""
        declared = ctx.document.subtree_ports(subtree_id)
        has_entry = any(
            m.kind == SUBTREE_TAG and m.node_id == subtree_id for m in ctx.document.node_models
        )
        used = None if has_entry else _keys_used(ctx, subtree_id)
        for name, _ in element.attributes:
            if not is_valid_port_name(name):
                continue
            if has_entry and name not in declared:
                known = ", ".join(declared) or "none"
                message = (
                    f"{element.describe()} passes the port [{name}], which the <TreeNodesModel> "
                    f"entry of SubTree '{subtree_id}' does not declare (its ports: {known})"
                )
            elif used is not None and name not in used:
                message = (
                    f"{element.describe()} passes the port [{name}], but tree '{subtree_id}' "
                    "never uses that key"
                )
            else:
                continue
            ctx.warn(
                ctx.loaded.index.attribute(element, name),
                element.filename,
                "undeclared-subtree-port",
                message,
            )


#: Every rule, by code.
RULES: Final[dict[str, Callable[[_Context], None]]] = {
    "assignment-in-precondition": _assignment_in_precondition,
    "unwritten-key": _unwritten_key,
    "unreachable-child": _unreachable_child,
    "unused-model": _unused_model,
    "undeclared-subtree-port": _undeclared_subtree_port,
}


def lint_loaded(loaded: LoadedFile, disable: Collection[str] = ()) -> list[Diagnostic]:
    """The warnings of the rules not in ``disable`` for a file already loaded."""
    if loaded.document is None:
        return []
    ctx = _Context(loaded, loaded.document)
    for code, rule in RULES.items():
        if code not in disable:
            rule(ctx)
    return ctx.found


def lint_file(
    path: str | Path, setup: Setup | None = None, disable: Collection[str] = ()
) -> list[Diagnostic]:
    """The load errors of a file (as :func:`~aiobt.check.validate_file`) and the warnings of
    every rule not in ``disable``, in file order.

    Raises:
        ValueError: ``disable`` names a rule that does not exist.
    """
    unknown = sorted(set(disable) - set(RULES))
    if unknown:
        raise ValueError(f"unknown lint rule(s): {', '.join(unknown)} (rules: {', '.join(RULES)})")
    loaded = load_file(path, setup)
    warnings = lint_loaded(loaded, disable)
    # The loader refuses a condition that assigns (a script-syntax error at the operator);
    # the rule's warning at the same place says it better: keep one of the two.
    flagged = {(d.filename, d.line, d.column) for d in warnings}
    errors = [
        d
        for d in loaded.diagnostics
        if not (d.code == "script-syntax" and (d.filename, d.line, d.column) in flagged)
    ]
    return sorted(errors + warnings, key=lambda d: d.sort_key)
