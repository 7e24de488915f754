"""BehaviorTreeFactory: node registrations, scripting enums, tree definitions, tree creation
(BT.CPP include/behaviortree_cpp/bt_factory.h, with the API names in snake_case)."""

from __future__ import annotations

from ._context import check_halt_timeout

__all__ = ("BehaviorTreeFactory", "NodeManifest", "NodeRegistration")

import enum
import gc
import inspect
import warnings
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, TypeVar

from ._registry import NodeBuilder, NodeManifest, NodeRegistration
from .blackboard import Blackboard
from .convert import converters_generation
from .errors import LogicError, RegistrationError
from .nodes.actions.test_node import TestNodeConfig
from .nodes.builtins import BUILTIN_NODES
from .nodes.coroutine import CoroActionNode
from .nodes.leaf import SimpleActionNode, SimpleConditionNode
from .nodes.tree_node import NodeConfig, TreeNode
from .ports import PortInfo, validate_port_name
from .status import NodeType
from .substitution import SubstitutionRule, parse_substitution_json
from .xml.builder import build_tree, check_document
from .xml.model import Document, PortModel, TreeDefinition
from .xml.plan import TreePlan, instantiate
from .xml.reader import ReaderLimits, read_file, read_text

if TYPE_CHECKING:
    from .tree import Tree

F = TypeVar("F", bound=Callable[..., Any])

#: Seconds a halted task gets to finish its cleanup before HaltTimeoutError.
DEFAULT_HALT_TIMEOUT = 5.0

#: How many parsed documents ``create_tree_from_text`` keeps, keyed by their text, so that a
#: service creating a tree per request from the same few texts parses each once.
DOCUMENT_CACHE_SIZE = 64
#: Texts longer than this (in characters) are parsed on every call, never cached: the cache
#: must stay small whatever the callers send.
CACHEABLE_TEXT = 1024 * 1024
#: The most characters the cached texts hold together (the oldest go first).
DOCUMENT_CACHE_CHARS = 4 * 1024 * 1024
#: How many tree plans a factory keeps (see ``BehaviorTreeFactory.create_tree``), and how
#: many nodes they may hold together (the least recently used go first; a tree larger than
#: that is built from its definition every time).
PLAN_CACHE_SIZE = 64
PLAN_CACHE_NODES = 200_000
#: The SubTree ports of a tree without a ``<TreeNodesModel>`` entry (one object, so that a
#: plan can tell it has not changed).
_NO_PORTS: Mapping[str, PortModel] = MappingProxyType({})


def _check_ports(registration_id: str, ports: Iterable[PortInfo]) -> tuple[PortInfo, ...]:
    result = tuple(ports)
    seen: set[str] = set()
    for info in result:
        if not isinstance(info, PortInfo):
            raise RegistrationError(
                f"node [{registration_id}]: ports must be declared with input_port(), "
                f"output_port() or bidirectional_port() (got {info!r})"
            )
        validate_port_name(info.name)
        if info.name in seen:
            raise RegistrationError(f"node [{registration_id}]: port [{info.name}] declared twice")
        seen.add(info.name)
    return result


class _CollectorPaused:
    """Parsing a text and creating a tree make many objects and almost no garbage: the
    cyclic collector, which would walk the objects made so far again and again (all of a
    large tree, several times), waits until they are made. (A class, not a generator
    context manager: it is entered for every tree created.)"""

    __slots__ = ("enabled",)

    def __enter__(self) -> None:
        self.enabled = gc.isenabled()
        gc.disable()

    def __exit__(self, *exc: object) -> None:
        if self.enabled:
            gc.enable()


def _collector_paused() -> _CollectorPaused:
    return _CollectorPaused()


class BehaviorTreeFactory:
    """Registers node types and tree definitions, and creates trees.

    Args:
        halt_timeout: seconds a halted task gets to finish its cleanup before the tree raises
            ``HaltTimeoutError`` (per tree; ``tree.halt_timeout`` changes it later).
        reader_limits: the XML reader's limits (size, depth, includes).
    """

    def __init__(
        self,
        *,
        halt_timeout: float = DEFAULT_HALT_TIMEOUT,
        reader_limits: ReaderLimits | None = None,
    ) -> None:
        self.halt_timeout = check_halt_timeout(halt_timeout)
        self.reader_limits = reader_limits if reader_limits is not None else ReaderLimits()
        self._registrations: dict[str, NodeRegistration] = {}
        self._enums: dict[str, int] = {}
        self._trees: dict[str, TreeDefinition] = {}
        #: filter -> rule, in the order the filters were first added.
        self._substitutions: dict[str, SubstitutionRule] = {}
        # What the registered documents contribute besides their trees, merged as they are
        # loaded: the documents themselves are not kept (a service that creates a tree per
        # request must not accumulate them).
        #: The ``main_tree_to_execute`` of the first document that named one.
        self._main_tree: str | None = None
        #: ``<TreeNodesModel>`` SubTree ports by tree ID (a later port of the same name wins).
        #: A tree's dict is replaced, never changed: a plan tells by its identity that the
        #: ports it was made with still hold.
        self._subtree_models: dict[str, dict[str, PortModel]] = {}
        #: (text, limits) -> its parsed document and the ``_version`` it was last checked
        #: at, least recently used first.
        self._parsed: OrderedDict[tuple[str, ReaderLimits], tuple[Document, int]] = OrderedDict()
        self._parsed_chars = 0
        #: Changes with every registration, enum or substitution rule: what a plan rests on
        #: besides the tree definitions (which it checks one by one).
        self._version = 0
        #: (tree ID, id of its definition) -> the plan of that tree and the (``_version``,
        #: converters generation) it was made at, least recently used first.
        self._plans: OrderedDict[tuple[str, int], tuple[TreePlan, tuple[int, int]]] = OrderedDict()
        self._plan_nodes = 0
        for registration_id, node_class in BUILTIN_NODES.items():
            self._register(
                registration_id,
                node_class,
                node_class,
                node_class.provided_ports(),
                builtin=True,
                plain=True,
            )

    # -- node registration --------------------------------------------------------------------
    def _register(
        self,
        registration_id: str,
        node_class: type[TreeNode],
        builder: NodeBuilder,
        ports: Iterable[PortInfo],
        *,
        node_type: NodeType | None = None,
        builtin: bool = False,
        description: str = "",
        plain: bool = False,
    ) -> None:
        if not registration_id:
            raise RegistrationError(f"invalid registration ID {registration_id!r}")
        if registration_id in self._registrations:
            raise RegistrationError(f"ID [{registration_id}] already registered")
        if registration_id in self._trees:
            raise RegistrationError(
                f"ID [{registration_id}] is already the ID of a registered behavior tree"
            )
        manifest = NodeManifest(
            registration_id,
            node_type if node_type is not None else node_class.node_type,
            _check_ports(registration_id, ports),
            description,
        )
        self._registrations[registration_id] = NodeRegistration(
            manifest, builder, node_class, builtin, plain
        )
        self._changed()

    def _changed(self) -> None:
        """A registration, enum or substitution rule changed: no plan made before holds."""
        self._version += 1
        self._plans.clear()
        self._plan_nodes = 0

    def register_node_type(
        self,
        registration_id: str,
        node_class: type[TreeNode],
        ports: Iterable[PortInfo] | None = None,
    ) -> None:
        """Register a ``TreeNode`` subclass; it is built as ``node_class(name, config)``.

        ``ports`` defaults to ``node_class.provided_ports()``.
        """
        # Checked at run time too: the type hint does not stop callers without a type checker.
        if not (isinstance(node_class, type) and issubclass(node_class, TreeNode)):  # type: ignore[redundant-expr]
            raise RegistrationError(
                f"register_node_type({registration_id!r}, ...) needs a TreeNode subclass "
                f"(got {node_class!r})"
            )
        if node_class.node_type is NodeType.UNDEFINED:
            raise RegistrationError(
                f"{node_class.__name__} must derive from an action, condition, control or "
                "decorator base class"
            )
        declared = node_class.provided_ports() if ports is None else ports
        self._register(registration_id, node_class, node_class, declared, plain=True)

    def register_builder(
        self,
        registration_id: str,
        builder: NodeBuilder,
        node_class: type[TreeNode],
        ports: Iterable[PortInfo] = (),
        *,
        node_type: NodeType | None = None,
    ) -> None:
        """Register a function that builds instances: ``builder(name, config) -> TreeNode``."""
        self._register(registration_id, node_class, builder, ports, node_type=node_type)

    def register_simple_action(
        self,
        registration_id: str,
        function: Callable[[Any], Any],
        ports: Iterable[PortInfo] = (),
    ) -> None:
        """Register ``def fn(node)`` or ``async def fn(node)`` as an action.

        A ``def`` runs in the tick and returns a status (or ``True``/``None`` for SUCCESS,
        ``False`` for FAILURE). An ``async def`` is a coroutine action: the node is RUNNING
        while its task is pending.
        """
        if _is_async(registration_id, function):

            def build_coroutine(name: str, config: NodeConfig) -> TreeNode:
                return CoroActionNode(name, config, function)

            self._register(registration_id, CoroActionNode, build_coroutine, ports, plain=True)
        else:

            def build_simple(name: str, config: NodeConfig) -> TreeNode:
                return SimpleActionNode(name, config, function)

            self._register(registration_id, SimpleActionNode, build_simple, ports, plain=True)

    def register_simple_condition(
        self,
        registration_id: str,
        function: Callable[[Any], Any],
        ports: Iterable[PortInfo] = (),
    ) -> None:
        """Register ``def fn(node)`` (or ``async def``) as a condition."""
        if _is_async(registration_id, function):

            def build_coroutine(name: str, config: NodeConfig) -> TreeNode:
                return CoroActionNode(name, config, function)

            self._register(
                registration_id,
                CoroActionNode,
                build_coroutine,
                ports,
                node_type=NodeType.CONDITION,
                plain=True,
            )
        else:

            def build_simple(name: str, config: NodeConfig) -> TreeNode:
                return SimpleConditionNode(name, config, function)

            self._register(registration_id, SimpleConditionNode, build_simple, ports, plain=True)

    def action(self, registration_id: str, ports: Iterable[PortInfo] = ()) -> Callable[[F], F]:
        """Decorator form of ``register_simple_action``."""

        def decorate(function: F) -> F:
            self.register_simple_action(registration_id, function, ports)
            return function

        return decorate

    def condition(self, registration_id: str, ports: Iterable[PortInfo] = ()) -> Callable[[F], F]:
        """Decorator form of ``register_simple_condition``."""

        def decorate(function: F) -> F:
            self.register_simple_condition(registration_id, function, ports)
            return function

        return decorate

    def unregister_builder(self, registration_id: str) -> None:
        """Forget a registration (built-ins cannot be removed)."""
        registration = self._registrations.get(registration_id)
        if registration is None:
            return
        if registration.builtin:
            raise LogicError(f"You can not remove the builtin registration ID [{registration_id}]")
        del self._registrations[registration_id]
        self._changed()

    def registration(self, registration_id: str) -> NodeRegistration | None:
        return self._registrations.get(registration_id)

    def registrations(self) -> dict[str, NodeRegistration]:
        """A copy of every registration by ID, built-ins included."""
        return dict(self._registrations)

    @property
    def manifests(self) -> Mapping[str, NodeManifest]:
        return {k: r.manifest for k, r in self._registrations.items()}

    def registered_ids(self) -> list[str]:
        return list(self._registrations)

    def write_tree_nodes_model_xml(self, include_builtin: bool = False) -> str:
        """The ``<TreeNodesModel>`` of the registered node types, sorted by ID, as BT.CPP's
        ``writeTreeNodesModelXML`` writes it: the palette Groot2 imports. The built-in
        nodes only with ``include_builtin``."""
        from .xml.writer import write_tree_nodes_model_xml

        return write_tree_nodes_model_xml(self, include_builtin)

    # -- substitution rules -------------------------------------------------------------------
    def add_substitution_rule(self, filter: str, rule: SubstitutionRule) -> None:
        """Build ``rule`` in place of the nodes ``filter`` matches, in the trees created from
        now on (BT.CPP ``addSubstitutionRule``).

        ``filter`` is an instance name, a registration ID, or a full path with the
        wildcards ``*`` and ``?``; ``rule`` is a registered ID (checked when a tree is
        created) or a ``TestNodeConfig``. When several filters match a node, the most
        specific wins (see ``aiobt.substitution``). Adding a filter again replaces its rule.

        Raises:
            RegistrationError: the filter is empty, or the rule is neither.
        """
        # Checked at run time too: the type hints do not stop callers without a type checker.
        if not isinstance(filter, str) or not filter:  # type: ignore[redundant-expr]
            raise RegistrationError(
                f"a substitution filter must be a non-empty string (got {filter!r})"
            )
        if not isinstance(rule, (str, TestNodeConfig)) or rule == "":  # type: ignore[redundant-expr]
            raise RegistrationError(
                f"the substitution rule of [{filter}] must be a registered ID or a "
                f"TestNodeConfig (got {rule!r})"
            )
        self._substitutions[filter] = rule
        self._changed()

    def load_substitution_rule_from_json(self, json_text: str) -> None:
        """Add the rules of a JSON document (BT.CPP ``loadSubstitutionRuleFromJSON``; the
        format is in ``aiobt.substitution``).

        Raises:
            RegistrationError: the document does not follow the format.
        """
        for filter_, rule in parse_substitution_json(json_text):
            self.add_substitution_rule(filter_, rule)

    def clear_substitution_rules(self) -> None:
        self._substitutions.clear()
        self._changed()

    @property
    def substitution_rules(self) -> Mapping[str, SubstitutionRule]:
        """The rules by filter, in the order they were added (a copy)."""
        return dict(self._substitutions)

    # -- scripting enums ----------------------------------------------------------------------
    def register_scripting_enum(self, name: str, value: int) -> None:
        """Make ``name`` usable in scripts (and enum-typed ports) as ``value``."""
        if isinstance(value, bool) or not isinstance(value, int):
            raise RegistrationError(f"enum [{name}] must have an integer value (got {value!r})")
        old = self._enums.get(name)
        if old is not None and old != value:
            raise RegistrationError(
                f"Registering the enum [{name}] twice with different values, first {old} "
                f"and later {value}"
            )
        if old is None:
            self._enums[name] = int(value)
            self._changed()

    def register_scripting_enums(self, enum_class: type[enum.IntEnum]) -> None:
        """Register every member of an ``IntEnum``."""
        for member in enum_class:
            self.register_scripting_enum(member.name, int(member.value))

    @property
    def scripting_enums(self) -> Mapping[str, int]:
        return self._enums

    # -- tree definitions ---------------------------------------------------------------------
    def register_behavior_tree_from_text(self, xml: str) -> None:
        """Load every ``<BehaviorTree>`` of a document (and of its includes).

        A tree ID registered before is replaced. The document's remarks (a missing
        ``BTCPP_format``...) are issued as :class:`~aiobt.errors.LoadWarning`.
        """
        self._add_text(xml, stacklevel=4)

    def register_behavior_tree_from_file(self, path: str | Path) -> None:
        """Load every ``<BehaviorTree>`` of a file; includes are relative to it."""
        self._add_document(read_file(path, limits=self.reader_limits), stacklevel=3)

    def _add_text(self, xml: str, *, stacklevel: int) -> Document:
        """Register the trees of *xml*, parsed and checked once while the text stays in the
        cache and the registrations stay the same.

        Only self-contained texts are cached: one with ``<include>`` reads files, which may
        change, relative to the working directory, which may change too.
        """
        key = (xml, self.reader_limits)
        cached = self._parsed.get(key)
        if cached is not None:
            self._parsed.move_to_end(key)
            document, checked = cached
            if checked != self._version:
                self._parsed[key] = (document, self._version)
            self._add_document(
                document, stacklevel=stacklevel, check=checked != self._version, warn=True
            )
            return document
        with _collector_paused():
            document = read_text(xml, limits=self.reader_limits)
        self._add_document(document, stacklevel=stacklevel)
        if len(xml) <= CACHEABLE_TEXT and not document.included_files:
            self._parsed[key] = (document, self._version)
            self._parsed_chars += len(xml)
            while (
                len(self._parsed) > DOCUMENT_CACHE_SIZE or self._parsed_chars > DOCUMENT_CACHE_CHARS
            ):
                (old, _), _ = self._parsed.popitem(last=False)
                self._parsed_chars -= len(old)
        return document

    def _add_document(
        self,
        document: Document,
        *,
        stacklevel: int = 2,
        check: bool = True,
        warn: bool | None = None,
    ) -> None:
        """Register the trees of *document*; ``stacklevel`` is that of the user's call, as
        seen from here, for the warnings; ``check=False`` skips the load-time checks and
        (unless ``warn``) the warnings, for tools that run and report them themselves
        (aiobt.check), and for a cached document checked with the same registrations."""
        if check:
            check_document(self, document)
        if check if warn is None else warn:
            for warning in document.warnings:
                warnings.warn(warning, stacklevel=stacklevel)
        for definition in document.trees:
            self._trees[definition.tree_id] = definition
        if self._main_tree is None:
            self._main_tree = document.main_tree_to_execute
        for model in document.node_models:
            if model.kind == "SubTree":
                ports = self._subtree_models.get(model.node_id, _NO_PORTS)
                if any(ports.get(port.name) is not port for port in model.ports):
                    merged = dict(ports)
                    for port in model.ports:
                        merged[port.name] = port
                    self._subtree_models[model.node_id] = merged

    def registered_behavior_trees(self) -> list[str]:
        return list(self._trees)

    def tree_definition(self, tree_id: str) -> TreeDefinition | None:
        return self._trees.get(tree_id)

    def subtree_ports(self, tree_id: str) -> Mapping[str, PortModel]:
        """The ports the registered ``<TreeNodesModel>`` sections declare for
        ``<SubTree ID="tree_id">``, merged in load order (empty when none does)."""
        return self._subtree_models.get(tree_id, _NO_PORTS)

    def clear_registered_behavior_trees(self) -> None:
        self._trees.clear()
        self._main_tree = None
        self._subtree_models.clear()
        self._plans.clear()
        self._plan_nodes = 0

    # -- tree creation ------------------------------------------------------------------------
    def create_tree(self, tree_id: str | None = None, blackboard: Blackboard | None = None) -> Tree:
        """Instantiate a registered tree. Without ``tree_id``: the ``main_tree_to_execute`` of
        the first document, or the only registered tree.

        The first creation of a tree checks it and keeps its plan (see :mod:`aiobt.xml.plan`);
        the next ones build its nodes from the plan, as long as the registrations, enums,
        substitution rules, converters and the definitions of its trees stay the same. The
        factory keeps ``PLAN_CACHE_SIZE`` plans of at most ``PLAN_CACHE_NODES`` nodes in all.
        """
        if tree_id is None:
            tree_id = self._default_main_tree()
        bb = blackboard if blackboard is not None else Blackboard.create()
        key = (tree_id, id(self._trees.get(tree_id)))
        kept = self._plans.get(key)
        if kept is not None:
            plan, generation = kept
            if self._holds(plan, generation):
                self._plans.move_to_end(key)
                with _collector_paused():
                    return instantiate(plan, bb, self._enums, self.halt_timeout)
            self._forget_plan(key)
        generation = (self._version, converters_generation())
        with _collector_paused():
            tree, plan = build_tree(self, tree_id, bb)
        self._keep_plan(key, plan, generation)
        return tree

    def _holds(self, plan: TreePlan, generation: tuple[int, int]) -> bool:
        """Whether ``plan`` still creates the tree its definitions describe."""
        if generation != (self._version, converters_generation()):
            return False
        trees = self._trees
        models = self._subtree_models
        for tree_id, definition, ports in plan.definitions:  # a loop: no generator per call
            if trees.get(tree_id) is not definition or models.get(tree_id, _NO_PORTS) is not ports:
                return False
        return True

    def _keep_plan(self, key: tuple[str, int], plan: TreePlan, generation: tuple[int, int]) -> None:
        if plan.size > PLAN_CACHE_NODES:
            return
        self._plans[key] = (plan, generation)
        self._plan_nodes += plan.size
        while len(self._plans) > PLAN_CACHE_SIZE or self._plan_nodes > PLAN_CACHE_NODES:
            self._forget_plan(next(iter(self._plans)))

    def _forget_plan(self, key: tuple[str, int]) -> None:
        self._plan_nodes -= self._plans.pop(key)[0].size

    def create_tree_from_text(self, xml: str, blackboard: Blackboard | None = None) -> Tree:
        """Register the trees of ``xml`` and create its main tree.

        Calling it again and again (a tree per request) keeps nothing per call: the trees of
        the text replace their earlier registration, and small caches save parsing the same
        text again (``DOCUMENT_CACHE_SIZE`` texts of at most ``DOCUMENT_CACHE_CHARS``
        characters in all) and checking the same tree again (see :meth:`create_tree`).
        """
        before = set(self._trees)
        document = self._add_text(xml, stacklevel=4)
        return self.create_tree(self._main_of(document, before), blackboard)

    def create_tree_from_file(self, path: str | Path, blackboard: Blackboard | None = None) -> Tree:
        """Register the trees of a file and create its main tree."""
        document = read_file(path, limits=self.reader_limits)
        before = set(self._trees)
        self._add_document(document, stacklevel=3)
        return self.create_tree(self._main_of(document, before), blackboard)

    def _main_of(self, document: Document, before: set[str]) -> str:
        """The tree to create from a document just registered (``before``: the tree IDs
        registered until then)."""
        main = document.main_tree_to_execute
        if main is None and len(document.trees) == 1:
            main = document.trees[0].tree_id
        if main is None:
            new = [t.tree_id for t in document.trees if t.tree_id not in before]
            if len(new) == 1:
                main = new[0]
        if main is None:
            main = self._default_main_tree()
        return main

    def _default_main_tree(self) -> str:
        if self._main_tree is not None:
            return self._main_tree
        if len(self._trees) == 1:
            return next(iter(self._trees))
        raise LogicError(
            "[main_tree_to_execute] was not specified correctly: name the tree to create, "
            f"one of {sorted(self._trees)}"
        )


def _is_async(registration_id: str, function: Callable[[Any], Any]) -> bool:
    """Whether ``function`` is a coroutine function: an ``async def`` (a partial or bound
    method of one too) or an object whose ``__call__`` is one. An async generator function
    is refused: it yields values, and an action returns one."""
    # The class's __call__, not callable(): what matters is whether calling it is async.
    call = getattr(type(function), "__call__", None)  # noqa: B004
    if inspect.isasyncgenfunction(function) or inspect.isasyncgenfunction(call):
        raise RegistrationError(
            f"{registration_id}: {function!r} is an async generator function (it yields): "
            "an action or condition is a def or an async def that returns its result"
        )
    return inspect.iscoroutinefunction(function) or inspect.iscoroutinefunction(call)
