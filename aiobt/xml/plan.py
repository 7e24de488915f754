"""A tree plan: what creating a tree found out, kept so that the next tree of the same
definition is only a matter of building node objects.

The builder (:mod:`aiobt.xml.builder`) records a plan while it creates a tree: for each node,
in creation order, the registration's builder, its name, path and uid, its ports as checked
and converted, its compiled scripts, the blackboard entries its ports declare, and, for a
SubTree, the scope it opens with its remappings. :func:`instantiate` replays it: no XML, no
port or script checks, no script compiling. What depends on the caller's blackboard is done
again: an entry a port declares is checked against an existing entry of another type, with
the builder's message.

A plan holds no node, blackboard or tree: the trees created from it share only immutable
data (the dicts of their configs and resolved ports, which nodes read and never change).
Whether a plan still describes the registered tree is the factory's business (it keys and
invalidates them, see ``BehaviorTreeFactory.create_tree``).
"""

from __future__ import annotations

__all__ = (
    "NodeStep",
    "NodeTemplate",
    "ScopeStep",
    "TreePlan",
    "construct",
    "declare_entry",
    "instantiate",
    "node_template",
    "shared_conditions",
)

import enum
import functools
import keyword
import sys
import types
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Final, NamedTuple, TypeAlias

from .._context import TreeContext
from ..blackboard import Blackboard
from ..errors import LogicError, PortError, ScriptSyntaxError, XMLError
from ..nodes.tree_node import NodeConfig, ResolvedPorts, SharedConditions, TreeNode
from ..ports import PortsList
from ..script.nodes import Program
from ..status import NodeStatus
from ..tree import SubtreeInfo, Tree
from .model import NodeElement, TreeDefinition

if TYPE_CHECKING:
    from .._registry import NodeBuilder, NodeRegistration

#: The deepest tree (levels, SubTrees included) the builder accepts.
MAX_TREE_DEPTH: Final = 5000
#: Python frames one level of a tick or halt takes (execute_tick, tick, halt_node...), and the
#: headroom left for the caller's own frames and the nodes' code.
_FRAMES_PER_LEVEL: Final = 4
_FRAME_MARGIN: Final = 500

#: How a node joins its parent: it is the root, a control's child (``add_child``; ``APPEND``
#: when that is ``ControlNode.add_child`` itself, done inline), a decorator's child.
ROOT: Final = 0
ADD_CHILD: Final = 1
SET_CHILD: Final = 2
APPEND: Final = 3


@dataclass(frozen=True, slots=True)
class ScopeStep:
    """The blackboard scope a SubTree opens for its tree.

    Attributes:
        tree_id: the ``<BehaviorTree>`` it instantiates.
        instance_path: its instance's path (``SubtreeInfo.instance_name``).
        operations: in the builder's order, ``(True, port, key)``: the port refers to
            ``key`` in the parent scope; ``(False, port, value)``: a literal port, stored in
            the scope itself.
        autoremap: ``_autoremap``.
    """

    tree_id: str
    instance_path: str
    operations: tuple[tuple[bool, str, object], ...]
    autoremap: bool


#: How to fill a new helper's slots: ``(the slot's setter, value)`` (see ``NodeTemplate``).
_HelperState: TypeAlias = tuple[tuple[Callable[[object, object], None], object], ...]


class NodeTemplate(NamedTuple):
    """A node's state right after its constructor ran, for a class whose constructors are
    all aiobt's (see :func:`node_template`): :func:`instantiate` gives a new instance that
    state instead of running the constructors again.

    The state is stored with the attributes' own ``STORE_ATTR`` in the order the
    constructors set them (``fill``, see ``_filler``): the instance keeps its attributes
    inline, as one its constructor made (an instance given a whole ``__dict__`` reads its
    attributes markedly slower, which the ticks would pay).

    Attributes:
        cls: the node's class.
        fill: ``fill(node, values)`` sets the attributes, in order.
        values: their values, with its registration ID and element; ``config``,
            ``_context`` and ``_conditions`` (at ``config_at``, ``context_at``,
            ``conditions_at``) are replaced per tree.
        fresh: ``(index, type, state)`` of the attributes that hold an object of the
            node's own, made anew for each node: an empty container (``children``, a
            Parallel's sets...) when ``state`` is None, else a helper of aiobt's (a Script's
            code, a Timeout's ``msec``) given ``state``: ``(the slot's setter, value)``, the
            value ``OWNER`` standing for the node.
    """

    cls: type[TreeNode]
    fill: Callable[[TreeNode, list[object]], None]
    values: tuple[object, ...]
    config_at: int
    context_at: int
    conditions_at: int
    fresh: tuple[tuple[int, type, _HelperState | None], ...]


#: In a helper's state (``NodeTemplate.fresh``): the node that owns it.
OWNER: Final = object()


class NodeStep(NamedTuple):
    """One node of a plan, in creation order (depth-first, children in document order).

    A named tuple: :func:`instantiate` unpacks it in one go.

    Attributes:
        parent: the index of the parent's step (-1 for the root).
        attach: ``ROOT``, ``ADD_CHILD``, ``APPEND`` or ``SET_CHILD``.
        scope: the index of the scope (``Tree.subtrees``) the node lives in.
        build: what builds it: ``build(name, config)``.
        entries: ``(key, type, converter)`` of the entries its ports declare, in order.
        conditions: its pre/post conditions (None without any), shared by the plan's trees.
        opens: for an expanded SubTree, the scope its tree lives in (the next scope).
        plain: whether ``build`` only calls the node class's constructor
            (``NodeRegistration.plain``): what it makes may then be replayed.
    """

    parent: int
    attach: int
    scope: int
    build: NodeBuilder
    name: str
    element: NodeElement
    registration_id: str
    path: str
    uid: int
    input_ports: dict[str, str]
    output_ports: dict[str, str]
    other_attributes: dict[str, str]
    manifest_ports: PortsList | None
    scripts: dict[str, str]
    resolved_ports: ResolvedPorts | None
    entries: tuple[tuple[str, Any, Callable[[str], object] | None], ...]
    conditions: SharedConditions | None
    opens: ScopeStep | None
    plain: bool


@dataclass(frozen=True, slots=True)
class TreePlan:
    """Everything :func:`instantiate` needs to create one registered tree again.

    Attributes:
        tree_id: the main tree's ID.
        steps: the nodes, in creation order.
        depth: the tree's depth, SubTrees included.
        registrations: the registrations the tree was made with (``registrations_of``).
        definitions: ``(tree_id, definition, SubTree ports)`` of every tree it expanded, as
            the registry returned them: the plan holds while the registry returns the same.
        uses_runner: whether a node of the tree needs the tree's runner
            (``TreeContext.uses_runner``; the node classes decide, and they are the plan's).
        templates: the step's templates (None: its constructor runs), one per step once
            the plan made its first tree (empty until then): taken from the nodes of that
            tree, the second one of its definition, so that creating a tree the first time
            does not pay for them.
    """

    tree_id: str
    steps: tuple[NodeStep, ...]
    depth: int
    registrations: Mapping[str, NodeRegistration]
    definitions: tuple[tuple[str, TreeDefinition, object], ...]
    uses_runner: bool
    templates: list[NodeTemplate | None] = field(default_factory=list)

    @property
    def size(self) -> int:
        """Its number of nodes."""
        return len(self.steps)


def instantiate(
    plan: TreePlan, blackboard: Blackboard, enums: Mapping[str, int], halt_timeout: float
) -> Tree:
    """A new tree from ``plan``, with ``blackboard`` as its root scope.

    The hottest loop of tree creation: ``NodeConfig.shared`` is inlined, and a node with a
    template is a copy of it (no constructor runs).
    """
    context = TreeContext(enums, halt_timeout)
    infos = [SubtreeInfo(plan.tree_id, "", blackboard)]
    scopes = [blackboard]
    scope_nodes = [infos[0].nodes]
    nodes: list[Any] = []
    append = nodes.append
    new_config = NodeConfig.__new__
    new_object = object.__new__
    weak = weakref.ref
    templates: list[NodeTemplate | None] = plan.templates
    taken: list[NodeTemplate | None] | None = None
    if not templates:  # the plan's first tree: its nodes give the templates
        taken = []
        templates = [None] * len(plan.steps)
    for (
        (
            parent,
            attach,
            scope_index,
            build,
            name,
            element,
            registration_id,
            path,
            uid,
            input_ports,
            output_ports,
            other_attributes,
            manifest_ports,
            scripts,
            resolved_ports,
            entries,
            conditions,
            opens,
            plain,
        ),
        template,
    ) in zip(plan.steps, templates, strict=True):
        scope = scopes[scope_index]
        for key, target, converter in entries:
            declare_entry(element, scope, key, target, converter)
        config = new_config(NodeConfig)
        config.blackboard = scope
        config.input_ports = input_ports
        config.output_ports = output_ports
        config.enums = enums
        config.path = path
        config.uid = uid
        config.other_attributes = other_attributes
        config.manifest_ports = manifest_ports
        config.conditions = scripts
        config.resolved_ports = resolved_ports
        if template is not None:
            cls, fill, constants, config_at, context_at, conditions_at, fresh = template
            node = new_object(cls)
            values = [*constants]
            values[config_at] = config
            values[context_at] = context
            values[conditions_at] = conditions
            for index, kind, owned in fresh:
                values[index] = kind() if owned is None else _owned(kind, owned, node)
            fill(node, values)
        else:
            node = construct(element, build, name, config)
            if taken is not None:
                taken.append(node_template(node, config, build, plain, registration_id, element))
            node.registration_id = registration_id
            node._element = element
            node._context = context
            if conditions is not None:
                node._conditions = conditions
        scope_nodes[scope_index].append(node)
        if attach == APPEND:
            owner = nodes[parent]
            children = owner.children
            node._parent = weak(owner)  # one weak reference per parent (CPython reuses it)
            node._child_index = len(children)
            children.append(node)
        elif attach == ADD_CHILD:
            nodes[parent].add_child(node)
        elif attach == SET_CHILD:
            nodes[parent].set_child(node)
        append(node)
        if opens is not None:
            child = Blackboard.create(scope)
            for remap, port, value in opens.operations:
                if remap:
                    child.add_subtree_remapping(port, value)  # type: ignore[arg-type]
                else:
                    child.create_local_entry(port, value)
            child.enable_autoremap(opens.autoremap)
            info = SubtreeInfo(opens.tree_id, opens.instance_path, child)
            infos.append(info)
            scopes.append(child)
            scope_nodes.append(info.nodes)
    ensure_recursion_limit(plan.depth)
    watch_blackboards(context, blackboard, infos)
    if taken is not None:
        plan.templates[:] = taken
    return Tree(
        nodes[0], context, infos, uses_runner=plan.uses_runner, registrations=plan.registrations
    )


def shared_conditions(scripts: list[tuple[str, Any]]) -> SharedConditions | None:
    """The conditions of a plan's node: ``(Conditions slot, compiled script)`` set."""
    if not scripts:
        return None
    conditions = SharedConditions()
    for slot, script in scripts:
        setattr(conditions, slot, script)
    return conditions


def node_template(
    node: TreeNode,
    config: NodeConfig,
    build: NodeBuilder,
    plain: bool,
    registration_id: str,
    element: NodeElement,
) -> NodeTemplate | None:
    """What :func:`instantiate` may replay instead of calling ``build(name, config)`` again,
    for ``node`` just built by it for ``registration_id`` at ``element`` (before it is
    installed in its tree); None when the constructor must run again (as BT.CPP calls it
    for every tree).

    Only for a ``plain`` builder (it only calls the class's constructor, see
    ``NodeRegistration.plain``) of a class whose ``__init__``, ``__new__`` and
    ``__setattr__`` are aiobt's own (a user's subclass that overrides ``__init__`` gets it
    called), and only when every attribute the constructor set is one every tree may share:
    an immutable value (a string, number, enum, compiled script: what the same constructor
    returns for every tree), the node's resolved ports (shared by the plan anyway), a value
    the builder passes to every node it builds (a registered function), or an empty
    container (a new one per node). Any other object (a helper holding the node, a queue of
    literals) makes the step call the constructor.
    """
    cls = type(node)
    if not plain or not _constructors_known(cls):
        return None
    # The state is read from a twin built alike: reading an instance's ``__dict__`` makes
    # it hold one, and read its attributes slower; ``node`` itself is left alone.
    try:
        twin = build(node.name, config)
    except Exception:  # it built once; else: no template, the constructor runs
        return None
    state = getattr(twin, "__dict__", None)
    if type(twin) is not cls or type(state) is not dict:
        return None
    _, port_info, inputs, outputs = twin._resolved_ports()
    fixed: list[object] | None = None
    names = tuple(state)
    if not all(_is_attribute_name(name) for name in names) or not set(names) >= _NODE_SLOTS:
        return None
    fresh: list[tuple[int, type, _HelperState | None]] = []
    for index, value in enumerate(state.values()):
        if (
            type(value) in _PLAIN
            or value is config
            or value is port_info
            or value is inputs
            or value is outputs
        ):
            continue
        if fixed is None:
            fixed = _fixed_arguments(build)
        if any(value is argument for argument in fixed) or _immutable(value):
            continue
        if type(value) in _CONTAINERS and not value:
            fresh.append((index, type(value), None))
            continue
        owned = _helper_state(value, twin)
        if owned is None:
            return None
        fresh.append((index, type(value), owned))
    constants = dict(state)
    constants["registration_id"] = registration_id
    constants["_element"] = element
    # Replaced per tree: the plan must not keep this tree's config (and its blackboard).
    constants["config"] = constants["_context"] = constants["_conditions"] = None
    return NodeTemplate(
        cls,
        _filler(names),
        tuple(constants.values()),
        names.index("config"),
        names.index("_context"),
        names.index("_conditions"),
        tuple(fresh),
    )


#: What ``TreeNode.__init__`` sets, and a template replaces or relies on.
_NODE_SLOTS: Final = frozenset({"config", "_context", "_conditions", "registration_id", "_element"})


def _is_attribute_name(name: object) -> bool:
    return isinstance(name, str) and name.isidentifier() and not keyword.iskeyword(name)


@functools.lru_cache(maxsize=256)
def _filler(names: tuple[str, ...]) -> Callable[[TreeNode, list[object]], None]:
    """``fill(node, values)``: ``node.<name> = value`` for each name, in order, as one
    tuple assignment (a constructor's own ``STORE_ATTR``: the attributes stay inline).

    The source is made of attribute names that aiobt's constructors set (checked to be
    identifiers), as ``dataclasses`` makes ``__init__``; never of the user's text.
    """
    targets = ", ".join(f"node.{name}" for name in names)
    namespace: dict[str, Any] = {}
    exec(f"def fill(node, values):\n    {targets}, = values\n", namespace)
    fill: Callable[[TreeNode, list[object]], None] = namespace["fill"]
    return fill


#: Containers a constructor may start empty (a new one per node).
_CONTAINERS: Final = (list, dict, set)


def _helper_state(helper: object, node: TreeNode) -> _HelperState | None:
    """The state of ``helper``, an object the node's constructor made (a Script's code),
    when a copy of it may stand for it: an instance with ``__slots__`` of a class of aiobt's
    (made without its constructor), whose slots hold the node or immutable values."""
    cls = type(helper)
    slots = vars(cls).get("__slots__")
    if (
        isinstance(helper, TreeNode)
        or not isinstance(slots, tuple)
        or not _constructors_known(cls)
        or cls.__mro__[1:] != (object,)
    ):
        return None
    items: list[tuple[Callable[[object, object], None], object]] = []
    for slot in slots:
        value = getattr(helper, slot, OWNER)
        if value is OWNER:
            continue  # not set: left unset
        if value is node:
            value = OWNER
        elif not _immutable(value):
            return None
        items.append((vars(cls)[slot].__set__, value))
    return tuple(items)


def _owned(
    cls: type, state: tuple[tuple[Callable[[object, object], None], object], ...], node: TreeNode
) -> object:
    """A new helper of ``node`` from its state (see ``_helper_state``)."""
    helper: object = object.__new__(cls)
    for set_slot, value in state:
        set_slot(helper, node if value is OWNER else value)
    return helper


def _constructors_known(cls: type) -> bool:
    """Whether making an instance of ``cls`` runs only aiobt's code."""
    return _known_constructors(cls)


@functools.lru_cache(maxsize=512)  # classes are hashable; the cache keeps 512 at most
def _known_constructors(cls: Any) -> bool:
    new: object = cls.__new__
    setattr_: object = cls.__setattr__
    if new is not object.__new__ or setattr_ is not object.__setattr__:
        return False
    return all(
        klass.__module__.startswith("aiobt.")
        for klass in cls.__mro__
        if klass is not object and "__init__" in vars(klass)
    )


def _fixed_arguments(build: NodeBuilder) -> list[object]:
    """The values a builder function passes to every node (its closure and defaults)."""
    values: list[object] = []
    if isinstance(build, types.FunctionType):
        values.extend(cell.cell_contents for cell in build.__closure__ or ())
        values.extend(build.__defaults__ or ())
    return values


def _immutable(value: object) -> bool:
    """A value no node changes in place, which trees may therefore share."""
    if value is None or type(value) in _ATOMS or isinstance(value, enum.Enum):
        return True
    if type(value) in (tuple, frozenset):
        return all(_immutable(item) for item in value)  # type: ignore[attr-defined]
    # A compiled script (``parse_script``): a pure function of its source, cached there.
    return isinstance(value, types.FunctionType) and isinstance(
        getattr(value, "program", None), Program
    )


_ATOMS: Final = (str, int, float, bool, bytes, complex)
#: The types of most attributes a constructor sets (checked first, by type alone).
_PLAIN: Final = frozenset({*_ATOMS, type(None), NodeStatus})


def construct(element: NodeElement, build: NodeBuilder, name: str, config: NodeConfig) -> TreeNode:
    """``build(name, config)``, its errors located at ``element``."""
    try:
        node = build(name, config)
    except _BUILD_ERRORS as exc:
        raise _located(element, exc) from _cause(exc)
    if not isinstance(node, TreeNode):
        raise _not_a_node(element, node)
    return node


#: The exceptions of a node's constructor reported as load errors at its element.
_BUILD_ERRORS: Final = (LogicError, ValueError, TypeError, KeyError)


def _located(element: NodeElement, exc: Exception) -> LogicError:
    """The error of a node's constructor, located at its element: a script syntax error
    says where the script is written, any other is an XMLError of the element."""
    if isinstance(exc, ScriptSyntaxError):
        return exc.located(f"{element.location}, {element.describe()}")
    return XMLError(f"{element.describe()}: {exc}", filename=element.filename, line=element.line)


def _cause(exc: Exception) -> Exception | None:
    """What ``_located(exc)`` is raised from: nothing for a script error (its message says
    it all), else the constructor's exception."""
    return None if isinstance(exc, ScriptSyntaxError) else exc


def _not_a_node(element: NodeElement, node: object) -> XMLError:
    return XMLError(
        f"{element.describe()}: the builder of [{element.node_id}] returned {node!r}, "
        "not a TreeNode",
        filename=element.filename,
        line=element.line,
    )


def declare_entry(
    element: NodeElement,
    blackboard: Blackboard,
    key: str,
    target: Any,
    converter: Callable[[str], object] | None,
) -> None:
    """Declare the entry a port ``{key}`` of type ``target`` refers to, or check that the
    existing entry has no other type."""
    entry = blackboard.get_entry(key)
    if entry is None:
        blackboard.create_entry(key, target, converter)
        return
    if (
        target is not None
        and entry.type is not None
        and entry.type is not target
        and entry.type is not str
    ):
        raise PortError(
            f"{element.location}, {element.describe()}: The creation of the tree failed "
            f"because the port [{key}] was initially created with type "
            f"[{type_name(entry.type)}] and, later type [{type_name(target)}] was used "
            "somewhere else."
        )


def type_name(target: Any) -> str:
    return getattr(target, "__name__", None) or str(target)


def ensure_recursion_limit(depth: int) -> None:
    """Ticks and halts recurse through the tree (a few frames per level), as in BT.CPP.

    Raise Python's recursion limit when a deep tree needs it, so that such a tree runs
    instead of failing with a RecursionError mid-tick; refuse trees deeper than
    ``MAX_TREE_DEPTH`` at creation time with a clear limit.
    """
    if depth > MAX_TREE_DEPTH:
        raise LogicError(
            f"the tree is {depth} levels deep (SubTrees included); aiobt supports at most "
            f"{MAX_TREE_DEPTH} levels"
        )
    needed = depth * _FRAMES_PER_LEVEL + _FRAME_MARGIN
    if sys.getrecursionlimit() < needed:
        sys.setrecursionlimit(needed)


def watch_blackboards(
    context: TreeContext, blackboard: Blackboard, infos: list[SubtreeInfo]
) -> None:
    """Writes to the tree's blackboards from outside a tick wake the tree."""
    scopes: dict[int, Blackboard] = {}
    for info in infos:
        if info.blackboard is not None:
            scopes[id(info.blackboard)] = info.blackboard
    parent = blackboard.parent
    while parent is not None:  # an external "global" blackboard above the main one
        scopes[id(parent)] = parent
        parent = parent.parent
    Blackboard.watch_all(scopes.values(), context.on_blackboard_write, _in_scope)


def _in_scope(context: TreeContext) -> bool:
    """Whether the tree of ``context`` is running (its scope is open): the blackboard then
    refuses writes from threads without an event loop."""
    return context.task_group is not None
