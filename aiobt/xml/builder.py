"""From the parsed model and the factory to a Tree (BT.CPP src/xml_parsing.cpp, instantiation).

Every LogicError of a tree is raised here, when the tree is loaded or created, never at tick
time: unknown IDs, child counts, undeclared ports, literals that do not convert, type clashes
between ports that share an entry, script syntax errors, SubTree recursion. The walk is
iterative, so a 5,000-deep chain of decorators builds without a RecursionError.
"""

from __future__ import annotations

__all__ = (
    "CONDITION_ATTRIBUTES",
    "MAX_TREE_DEPTH",
    "build_tree",
    "check_document",
    "check_element_alone",
    "check_tree_id",
    "registrations_of",
)

import difflib
import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Final

from .._context import TreeContext
from ..blackboard import Blackboard, is_strongly_typed
from ..convert import convert_from_string, converter_for, parse_number_literal
from ..errors import LogicError, PortError, ScriptSyntaxError, UnknownNodeError, XMLError
from ..nodes.actions.test_node import TestNode, TestNodeConfig
from ..nodes.builtins import REQUIRED_PORTS
from ..nodes.control_node import ControlNode
from ..nodes.decorator_node import DecoratorNode
from ..nodes.decorators.subtree_node import SubTreeNode
from ..nodes.tree_node import Conditions, NodeConfig, TreeNode
from ..ports import PortDirection, PortInfo, blackboard_key, is_valid_port_name
from ..script import parse_script
from ..script.lint import check_condition
from ..status import NodeType
from ..substitution import SubstitutionRule, best_rule
from ..tree import SubtreeInfo, Tree
from .model import Document, NodeElement, TreeDefinition
from .plan import (
    ADD_CHILD,
    APPEND,
    MAX_TREE_DEPTH,
    ROOT,
    SET_CHILD,
    NodeStep,
    ScopeStep,
    TreePlan,
    construct,
    declare_entry,
    ensure_recursion_limit,
    shared_conditions,
    type_name,
    watch_blackboards,
)

if TYPE_CHECKING:
    from .._registry import NodeBuilder, NodeRegistration, Registry

#: XML attribute -> the Conditions slot it fills, in BT.CPP's order (its PreCond, then
#: PostCond enums): the order write_tree_to_xml writes them in.
CONDITION_ATTRIBUTES: Final = {
    "_failureIf": "failure_if",
    "_successIf": "success_if",
    "_skipIf": "skip_if",
    "_while": "while_",
    "_onHalted": "on_halted",
    "_onFailure": "on_failure",
    "_onSuccess": "on_success",
    "_post": "post",
}
#: The attributes whose script is a test: its value must not be an assignment.
PRE_CONDITIONS: Final = frozenset({"_failureIf", "_successIf", "_skipIf", "_while"})
_AUTOREMAP: Final = "_autoremap"
_TRUE_WORDS: Final = {
    "true": True,
    "True": True,
    "TRUE": True,
    "1": True,
    "false": False,
    "False": False,
    "FALSE": False,
    "0": False,
}


def registrations_of(tree: Tree) -> Mapping[str, NodeRegistration]:
    """The registrations of the factory that created ``tree``, as they were then."""
    return tree._registrations


def _where(element: NodeElement) -> str:
    return f"{element.location}, {element.describe()}"


def _suggest(factory: Registry, node_id: str) -> list[str]:
    return difflib.get_close_matches(node_id, factory.registered_ids(), n=3, cutoff=0.6)


# -- load-time checks (registerBehaviorTreeFromText) --------------------------------------------
def check_document(factory: Registry, document: Document) -> None:
    """The checks BT.CPP runs when a document is registered (VerifyXML)."""
    for definition in document.trees:
        check_tree_id(factory, definition)
        for element in definition.root.iter_nodes():
            _check_element(factory, element)


def check_tree_id(factory: Registry, definition: TreeDefinition) -> None:
    """A ``<BehaviorTree ID>`` must not be the ID of a registered node."""
    if factory.registration(definition.tree_id) is not None:
        raise XMLError(
            f"The attribute [ID] of tag <BehaviorTree> must not use the name of a "
            f"registered Node: '{definition.tree_id}'",
            filename=definition.filename,
            line=definition.line,
        )


def check_element_alone(factory: Registry, element: NodeElement, tree_id: str) -> None:
    """Every check of one element, without its children: the load-time checks, then its
    instantiation in a blackboard of its own (ports, literals, scripts, SubTree remapping).

    For tools that report every error of a document (``aiobt validate``), not just the first;
    what needs the whole tree (type clashes between ports, indirect SubTree recursion, depth)
    is left to :func:`build_tree`.
    """
    _check_element(factory, element)
    builder = _Builder(factory, Blackboard.create())
    info = SubtreeInfo(tree_id, "", builder.blackboard)
    frame = _Frame(element, None, info, "", (tree_id,))
    if element.is_subtree:
        builder._subtree(frame, 0)
    else:
        builder._node(frame)


def _check_element(factory: Registry, element: NodeElement) -> None:
    if element.is_subtree:
        if element.children:
            raise element.error(
                f"<SubTree> with ID '{element.subtree_id}' should not have any child"
            )
        if element.subtree_id and factory.registration(element.subtree_id) is not None:
            raise element.error(
                f"<SubTree> ID '{element.subtree_id}' is the name of a registered node, "
                "not of a behavior tree"
            )
        return
    registration = factory.registration(element.node_id)
    if registration is None:
        raise UnknownNodeError(
            element.node_id,
            _suggest(factory, element.node_id),
            filename=element.filename,
            line=element.line,
        )
    node_type = registration.manifest.node_type
    count = len(element.children)
    if node_type is NodeType.DECORATOR and count != 1:
        raise element.error(f"The node '{element.node_id}' must have exactly 1 child")
    if node_type is NodeType.CONTROL and count == 0:
        raise element.error(f"The node '{element.node_id}' must have 1 or more children")
    if element.node_id == "TryCatch" and count < 2:
        raise element.error("The node 'TryCatch' must have at least 2 children")
    if node_type in (NodeType.ACTION, NodeType.CONDITION) and count:
        raise element.error(f"The node '{element.node_id}' must not have any child")
    if element.node_id == "ReactiveSequence":
        asyncs = sum(1 for child in element.children if child.node_id == "AsyncSequence")
        if asyncs > 1:
            raise element.error("A ReactiveSequence cannot have more than one async child.")


# -- instantiation (createTree) -----------------------------------------------------------------
@dataclass
class _Frame:
    """One element still to instantiate, with the scope it lives in."""

    element: NodeElement
    parent: TreeNode | None
    info: SubtreeInfo
    prefix: str
    chain: tuple[str, ...]
    depth: int = 1
    #: The parent's index in the plan's steps, and the index of ``info`` in the tree's scopes.
    parent_step: int = -1
    scope: int = 0


@dataclass(slots=True)
class _Made:
    """How the builder made one node: what its plan step replays."""

    build: NodeBuilder
    name: str
    config: NodeConfig
    registration_id: str
    entries: list[tuple[str, Any, Callable[[str], object] | None]]
    conditions: list[tuple[str, Any]]
    plain: bool
    opens: ScopeStep | None = None


class _Builder:
    def __init__(self, factory: Registry, blackboard: Blackboard) -> None:
        self.factory = factory
        self.enums: Mapping[str, int] = factory.scripting_enums
        self.context = TreeContext(self.enums, factory.halt_timeout)
        self.blackboard = blackboard
        self.uids = itertools.count(1)
        self.subtrees: list[SubtreeInfo] = []
        self.subtree_paths: set[str] = set()
        self.substitutions = factory.substitution_rules
        #: The trees expanded, with the SubTree ports read for them: what the plan rests on.
        self.definitions: dict[str, tuple[TreeDefinition, object]] = {}

    def build(self, tree_id: str) -> tuple[Tree, TreePlan]:
        """The tree, and the plan that creates it again."""
        definition = self._definition(tree_id, None)
        main = SubtreeInfo(tree_id, "", self.blackboard)
        self.subtrees.append(main)
        root: TreeNode | None = None
        deepest = 0
        steps: list[NodeStep] = []
        stack = [_Frame(definition.root, None, main, "", (tree_id,))]
        while stack:
            frame = stack.pop()
            deepest = max(deepest, frame.depth)
            index = len(steps)
            if frame.element.is_subtree:
                node, made, children = self._subtree(frame, index)
            else:
                node, made = self._node(frame)
                # A leaf substituted for a control or decorator replaces its whole branch.
                has_children = isinstance(node, (ControlNode, DecoratorNode))
                children = [
                    _Frame(
                        child,
                        node,
                        frame.info,
                        frame.prefix,
                        frame.chain,
                        frame.depth + 1,
                        index,
                        frame.scope,
                    )
                    for child in (frame.element.children if has_children else ())
                ]
            frame.info.nodes.append(node)
            if frame.parent is None:
                root = node
                attach = ROOT
            else:
                attach = _attach(frame.parent, node)
            steps.append(_step(frame, node, made, attach))
            stack.extend(reversed(children))
        assert root is not None
        ensure_recursion_limit(deepest)
        watch_blackboards(self.context, self.blackboard, self.subtrees)
        registrations = self.factory.registrations()
        tree = Tree(root, self.context, self.subtrees, registrations=registrations)
        plan = TreePlan(
            tree_id,
            tuple(steps),
            deepest,
            registrations,
            tuple((key, d, ports) for key, (d, ports) in self.definitions.items()),
            self.context.uses_runner,
        )
        return tree, plan

    def _definition(self, tree_id: str, element: NodeElement | None) -> TreeDefinition:
        definition = self.factory.tree_definition(tree_id)
        if definition is not None:
            self.definitions[tree_id] = (definition, self.factory.subtree_ports(tree_id))
        else:
            known = self.factory.registered_behavior_trees()
            message = f"Can't find a tree with name: {tree_id}"
            close = difflib.get_close_matches(tree_id, known, n=3, cutoff=0.6)
            if close:
                message += f" (did you mean {', '.join(repr(c) for c in close)}?)"
            if element is not None:
                raise element.error(message)
            raise LogicError(message)
        return definition

    # -- ordinary nodes -----------------------------------------------------------------------
    def _node(self, frame: _Frame) -> tuple[TreeNode, _Made]:
        element = frame.element
        registration = self.factory.registration(element.node_id)
        if registration is None:
            raise UnknownNodeError(
                element.node_id,
                _suggest(self.factory, element.node_id),
                filename=element.filename,
                line=element.line,
            )
        manifest = registration.manifest
        uid = next(self.uids)
        name = element.instance_name
        path = frame.prefix + name + (f"::{uid}" if name == element.node_id else "")
        blackboard = frame.info.blackboard
        conditions: list[tuple[str, Any]] = []
        entries: list[tuple[str, Any, Callable[[str], object] | None]] = []
        inputs: dict[str, str] = {}
        outputs: dict[str, str] = {}
        others: dict[str, str] = {}
        scripts: dict[str, str] = {}
        literals: dict[str, object] = {}
        for attribute, value in element.attributes:
            if attribute == "name":
                continue
            slot = CONDITION_ATTRIBUTES.get(attribute)
            if slot is not None:
                conditions.append((slot, self._script(element, attribute, value)))
                scripts[attribute] = value
                continue
            if not is_valid_port_name(attribute):
                others[attribute] = value
                continue
            info = manifest.port(attribute)
            if info is None:
                raise PortError(
                    f"{_where(element)}: a port with name [{attribute}] is found in the XML "
                    f"but not in the provided ports of its registered node type "
                    f"[{manifest.registration_id}]" + _known_ports(manifest.ports)
                )
            self._bind_port(element, blackboard, info, value, inputs, outputs, literals, entries)
        for info in manifest.ports:
            if info.name in inputs or info.name in outputs:
                continue
            default = info.default
            if not isinstance(default, str):
                continue
            if info.direction is not PortDirection.OUTPUT:
                inputs[info.name] = default
            if info.direction is not PortDirection.INPUT and blackboard_key(info.name, default):
                outputs[info.name] = default
        config = NodeConfig(
            blackboard,
            input_ports=inputs,
            output_ports=outputs,
            enums=self.enums,
            path=path,
            uid=uid,
            other_attributes=others,
            manifest_ports=manifest.ports,
            conditions=scripts,
        )
        substitute = self._substitute(element, name, element.node_id, path)
        if substitute is None:
            build = registration.builder
            node = construct(element, build, name, config)
            registration_id = manifest.registration_id
            plain = registration.plain
            if registration.builtin:
                _check_required_ports(element, manifest.registration_id, inputs)
        else:
            node, registration_id, build, plain = self._construct_substitute(
                element, substitute, name, config
            )
        for port, literal in literals.items():
            node.set_literal(port, literal)
        self._install(node, element, registration_id, conditions)
        return node, _Made(build, name, config, registration_id, entries, conditions, plain)

    # -- substitution rules -------------------------------------------------------------------
    def _substitute(
        self, element: NodeElement, name: str, registration_id: str, path: str
    ) -> tuple[str, SubstitutionRule] | None:
        if not self.substitutions:
            return None
        return best_rule(self.substitutions, name, registration_id, path)

    def _construct_substitute(
        self,
        element: NodeElement,
        substitute: tuple[str, SubstitutionRule],
        name: str,
        config: NodeConfig,
    ) -> tuple[TreeNode, str, NodeBuilder, bool]:
        """The node a substitution rule builds instead, its registration ID, builder, and
        whether the builder is plain (see ``NodeRegistration.plain``)."""
        filter_, rule = substitute
        if isinstance(rule, TestNodeConfig):

            def build_test_node(name: str, config: NodeConfig) -> TreeNode:
                return TestNode(name, config, rule)

            try:
                return build_test_node(name, config), "TestNode", build_test_node, True
            except ScriptSyntaxError as exc:
                raise exc.located(f"{_where(element)}, substitution rule [{filter_}]") from None
            except LogicError as exc:
                raise XMLError(
                    f"{element.describe()}, substitution rule [{filter_}]: {exc}",
                    filename=element.filename,
                    line=element.line,
                ) from None
        registration = self.factory.registration(rule)
        if registration is None:
            raise XMLError(
                f"{element.describe()}: Substituted Node ID [{rule}] not found (substitution "
                f"rule [{filter_}])",
                filename=element.filename,
                line=element.line,
            )
        kind = registration.manifest.node_type
        if kind in (NodeType.CONTROL, NodeType.DECORATOR) and not element.children:
            raise XMLError(
                f"{element.describe()}: the substitution rule [{filter_}] builds the "
                f"{kind.value.lower()} [{rule}], which needs children, in place of a node "
                "without any",
                filename=element.filename,
                line=element.line,
            )
        build = registration.builder
        return construct(element, build, name, config), rule, build, registration.plain

    def _install(
        self,
        node: TreeNode,
        element: NodeElement,
        registration_id: str,
        scripts: list[tuple[str, Any]],
    ) -> None:
        node.registration_id = registration_id
        node._element = element
        node._context = self.context
        if scripts:
            conditions = Conditions()
            for slot, script in scripts:
                setattr(conditions, slot, script)
            node._conditions = conditions

    def _script(self, element: NodeElement, attribute: str, code: str) -> Any:
        try:
            script = parse_script(code)
            if attribute in PRE_CONDITIONS:
                check_condition(script.program)
            return script
        except ScriptSyntaxError as exc:
            raise exc.located(element.attribute_location(attribute, code)) from None

    def _bind_port(
        self,
        element: NodeElement,
        blackboard: Blackboard,
        info: PortInfo,
        value: str,
        inputs: dict[str, str],
        outputs: dict[str, str],
        literals: dict[str, object],
        entries: list[tuple[str, Any, Callable[[str], object] | None]],
    ) -> None:
        direction = info.direction
        if direction is not PortDirection.OUTPUT:
            inputs[info.name] = value
        if direction is not PortDirection.INPUT:
            outputs[info.name] = value
        key = blackboard_key(info.name, value)
        target = info.type
        if key is None:
            if not is_strongly_typed(target) or target is str:
                return
            if converter_for(target) is None:
                raise PortError(
                    f'{_where(element)}: The port with name "{info.name}" and value "{value}" '
                    f"can not be converted to {type_name(target)}: no string converter for "
                    "this type. Register one with aiobt.register_converter("
                    f"{type_name(target)}, parse), or pass the value through the blackboard"
                )
            try:
                converted = convert_from_string(value, target, self.enums)
            except ValueError as exc:
                raise PortError(
                    f'{_where(element)}: The port with name "{info.name}" and value "{value}" '
                    f"can not be converted to {type_name(target)} ({exc})"
                ) from None
            if direction is not PortDirection.OUTPUT:
                literals[info.name] = converted
            return
        converter = converter_for(target) if target else None
        entries.append((key, target, converter))
        declare_entry(element, blackboard, key, target, converter)

    # -- subtrees -----------------------------------------------------------------------------
    def _subtree(self, frame: _Frame, index: int) -> tuple[TreeNode, _Made, list[_Frame]]:
        """The SubTree node of ``frame`` (step ``index`` of the plan), how it was made, and
        the frame of its tree's root (none when a substitution rule replaced it)."""
        element = frame.element
        subtree_id = element.subtree_id or ""
        if subtree_id in frame.chain:
            cycle = " -> ".join((*frame.chain[frame.chain.index(subtree_id) :], subtree_id))
            raise element.error(
                f"Recursive behavior tree cycle detected: tree '{subtree_id}' references "
                f"itself (directly or indirectly): {cycle}"
            )
        uid = next(self.uids)
        written = element.name
        # The instance's path (its nodes' prefix) and the SubTree node's own full path differ
        # when the name is the ID: <SubTree ID="A" name="A"/> is the instance "A" but the
        # node "A::<uid>", as for any node named like its ID (BT.CPP xml_parsing.cpp).
        path = frame.prefix + (written if written is not None else f"{subtree_id}::{uid}")
        name = written if written is not None else subtree_id
        node_path = frame.prefix + name + (f"::{uid}" if name == subtree_id else "")
        substituted = self._substituted_subtree(frame, name, node_path, uid)
        if substituted is not None:
            return (*substituted, [])
        definition = self._definition(subtree_id, element)
        if path in self.subtree_paths:
            raise element.error(
                f"Duplicate SubTree path detected: '{path}'. Give each SubTree instance under "
                "the same parent a different name attribute."
            )
        self.subtree_paths.add(path)
        parent_bb = frame.info.blackboard
        child_bb = Blackboard.create(parent_bb)
        conditions: list[tuple[str, Any]] = []
        operations: list[tuple[bool, str, object]] = []
        scripts: dict[str, str] = {}
        autoremap = False
        #: The port attributes as written: BT.CPP keeps them as the node's input ports.
        given: dict[str, str] = {}
        for attribute, value in element.attributes:
            if attribute == "name":
                continue
            slot = CONDITION_ATTRIBUTES.get(attribute)
            if slot is not None:
                conditions.append((slot, self._script(element, attribute, value)))
                scripts[attribute] = value
            elif attribute == _AUTOREMAP:
                flag = _TRUE_WORDS.get(value.strip())
                if flag is None:
                    raise element.error(f'_autoremap="{value}" is not a boolean')
                autoremap = flag
            elif is_valid_port_name(attribute):
                given[attribute] = value
                operations.append(self._remap(element, child_bb, attribute, value))
        for port in self.factory.subtree_ports(subtree_id).values():
            if port.name in given:
                continue
            if port.default is not None:
                if not autoremap:
                    operations.append(self._remap(element, child_bb, port.name, port.default))
            elif not autoremap:
                raise element.error(
                    f'In the <TreeNodesModel> the <Subtree ID="{subtree_id}"> is defining a '
                    f"mandatory port called [{port.name}], but you are not remapping it"
                )
        child_bb.enable_autoremap(autoremap)
        config = NodeConfig(
            parent_bb,
            input_ports=given,
            enums=self.enums,
            path=node_path,
            uid=uid,
            conditions=scripts,
        )

        def build(name: str, config: NodeConfig, subtree_id: str = subtree_id) -> TreeNode:
            return SubTreeNode(name, config, subtree_id)

        node = build(name, config)
        self._install(node, element, "SubTree", conditions)
        info = SubtreeInfo(subtree_id, path, child_bb)
        self.subtrees.append(info)
        child = _Frame(
            definition.root,
            node,
            info,
            path + "/",
            (*frame.chain, subtree_id),
            frame.depth + 1,
            index,
            len(self.subtrees) - 1,
        )
        opens = ScopeStep(subtree_id, path, tuple(operations), autoremap)
        made = _Made(build, name, config, "SubTree", [], conditions, True, opens)
        return node, made, [child]

    def _substituted_subtree(
        self, frame: _Frame, name: str, node_path: str, uid: int
    ) -> tuple[TreeNode, _Made] | None:
        """The node a substitution rule builds in place of a SubTree (which is then not
        expanded), or ``None``."""
        element = frame.element
        substitute = self._substitute(element, name, "SubTree", node_path)
        if substitute is None:
            return None
        conditions: list[tuple[str, Any]] = []
        scripts: dict[str, str] = {}
        ports: dict[str, str] = {}
        for attribute, value in element.attributes:
            slot = CONDITION_ATTRIBUTES.get(attribute)
            if slot is not None:
                conditions.append((slot, self._script(element, attribute, value)))
                scripts[attribute] = value
            elif is_valid_port_name(attribute):
                ports[attribute] = value
        config = NodeConfig(
            frame.info.blackboard,
            input_ports=ports,
            enums=self.enums,
            path=node_path,
            uid=uid,
            conditions=scripts,
        )
        node, registration_id, build, plain = self._construct_substitute(
            element, substitute, name, config
        )
        self._install(node, element, registration_id, conditions)
        return node, _Made(build, name, config, registration_id, [], conditions, plain)

    @staticmethod
    def _remap(
        element: NodeElement, child_bb: Blackboard, port: str, value: str
    ) -> tuple[bool, str, object]:
        """Remap or store one SubTree port; what the plan replays (see ``ScopeStep``)."""
        key = blackboard_key(port, value)
        if key is not None:
            child_bb.add_subtree_remapping(port, key)
            return True, port, key
        # BT.CPP 4.10 types SubTree literals: "41" -> int, "4.5" -> float, "1;2" -> string.
        try:
            number = parse_number_literal(value)
        except ValueError as exc:
            raise element.error(f"{element.describe()} port [{port}]: {exc}") from None
        literal = value if number is None else number
        child_bb.create_local_entry(port, literal)
        return False, port, literal


def _check_required_ports(
    element: NodeElement, registration_id: str, inputs: Mapping[str, str]
) -> None:
    """A built-in missing a port it cannot tick without is refused when the tree is created
    (BT.CPP loads it and fails on every tick); checked after the node's own constructor, so
    the nodes that check their ports themselves keep their messages."""
    for port in REQUIRED_PORTS.get(registration_id, ()):
        if port not in inputs:
            raise element.error(
                f"{element.describe()}: Missing required port [{port}] in {registration_id}: "
                f'it has no default value (write {port}="...")'
            )


def _attach(parent: TreeNode, child: TreeNode) -> int:
    """Make ``child`` a child of ``parent``; how (``ADD_CHILD``, ``SET_CHILD``)."""
    if isinstance(parent, ControlNode):
        parent.add_child(child)
        return APPEND if type(parent).add_child is ControlNode.add_child else ADD_CHILD
    if isinstance(parent, DecoratorNode):
        parent.set_child(child)
        return SET_CHILD
    raise LogicError(f"node '{parent.full_path}' cannot have children")


def _step(frame: _Frame, node: TreeNode, made: _Made, attach: int) -> NodeStep:
    """The plan's record of ``node``, built from ``frame`` as ``made`` says."""
    config = made.config
    return NodeStep(
        frame.parent_step,
        attach,
        frame.scope,
        made.build,
        made.name,
        frame.element,
        made.registration_id,
        config.path,
        config.uid,
        config.input_ports,
        config.output_ports,
        config.other_attributes,
        config.manifest_ports,
        config.conditions,
        node._resolved_ports(),
        tuple(made.entries),
        shared_conditions(made.conditions),
        made.opens,
        made.plain,
    )


def _known_ports(ports: tuple[PortInfo, ...]) -> str:
    if not ports:
        return " (it declares no ports)"
    return f" (its ports: {', '.join(p.name for p in ports)})"


def build_tree(
    factory: Registry, tree_id: str, blackboard: Blackboard | None = None
) -> tuple[Tree, TreePlan]:
    """Instantiate the registered tree ``tree_id`` with ``blackboard`` as its root scope, and
    the plan that instantiates it again (:func:`aiobt.xml.plan.instantiate`)."""
    bb = blackboard if blackboard is not None else Blackboard.create()
    return _Builder(factory, bb).build(tree_id)
