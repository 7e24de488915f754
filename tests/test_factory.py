"""BehaviorTreeFactory and the builder: registrations, ports, errors located in the XML."""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Any

import anyio
import anyio.lowlevel
import pytest

import aiobt
from aiobt import NodeStatus, input_port, output_port

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
RUNNING = NodeStatus.RUNNING


def wrap(body: str, *more: str) -> str:
    trees = "".join(more)
    return (
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        f'<BehaviorTree ID="Main">{body}</BehaviorTree>{trees}</root>'
    )


class Color(enum.IntEnum):
    RED = 1
    GREEN = 2


class Goal(aiobt.SyncActionNode):
    ports = (
        input_port("goal", int, default=7),
        input_port("color", Color, default=Color.RED),
        output_port("out", int),
    )

    def tick(self) -> NodeStatus:
        self.set_output("out", self.get_input("goal") * 10 + int(self.get_input("color")))
        return SUCCESS


def factory_with(**nodes: type[aiobt.TreeNode]) -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    for name, cls in nodes.items():
        factory.register_node_type(name, cls)
    return factory


async def run(tree: aiobt.Tree) -> NodeStatus:
    async with tree:
        return await tree.tick_once()


class TestRegistration:
    def test_duplicate_id_is_refused(self) -> None:
        factory = factory_with(Goal=Goal)
        with pytest.raises(aiobt.RegistrationError, match=r"ID \[Goal\] already registered"):
            factory.register_node_type("Goal", Goal)

    def test_builtin_cannot_be_removed(self) -> None:
        with pytest.raises(aiobt.LogicError, match="builtin registration ID"):
            aiobt.BehaviorTreeFactory().unregister_builder("Sequence")

    def test_reserved_port_name_is_refused(self) -> None:
        with pytest.raises(aiobt.RegistrationError, match="invalid port name 'name'"):
            input_port("name")

    def test_output_default_must_be_a_pointer(self) -> None:
        with pytest.raises(aiobt.RegistrationError, match="can only refer to a blackboard entry"):
            output_port("out", int, default="3")

    def test_enum_registered_twice_with_another_value(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        factory.register_scripting_enum("RED", 1)
        with pytest.raises(aiobt.RegistrationError, match="first 1 and later 2"):
            factory.register_scripting_enum("RED", 2)

    def test_register_node_type_needs_a_tree_node(self) -> None:
        with pytest.raises(aiobt.RegistrationError, match="needs a TreeNode subclass"):
            aiobt.BehaviorTreeFactory().register_node_type("X", int)  # type: ignore[arg-type]


class TestPorts:
    async def test_literals_defaults_and_outputs(self) -> None:
        factory = factory_with(Goal=Goal)
        factory.register_scripting_enums(Color)
        tree = factory.create_tree_from_text(
            wrap('<Sequence><Goal goal="4" color="GREEN" out="{a}"/><Goal out="{b}"/></Sequence>')
        )
        assert await run(tree) is SUCCESS
        bb = tree.root_blackboard()
        assert (bb.get("a"), bb.get("b")) == (42, 71)

    async def test_input_from_the_blackboard_is_converted(self) -> None:
        tree = factory_with(Goal=Goal).create_tree_from_text(wrap('<Goal goal="{g}" out="{a}"/>'))
        tree.root_blackboard().set("g", "5")
        assert await run(tree) is SUCCESS
        assert tree.root_blackboard().get("a") == 51

    def test_bad_literal_fails_the_load_with_file_and_line(self) -> None:
        factory = factory_with(Goal=Goal)
        with pytest.raises(aiobt.PortError) as info:
            factory.create_tree_from_text(wrap('\n<Goal goal="abc"/>'))
        message = str(info.value)
        assert message.startswith('line 2, <Goal>: The port with name "goal" and value "abc"')
        assert "can not be converted to int" in message

    def test_5000_digit_literal_fails_the_load_with_its_location(self) -> None:
        huge = "1" * 5000
        with pytest.raises(aiobt.PortError) as info:
            factory_with(Goal=Goal).create_tree_from_text(wrap(f'\n<Goal goal="{huge}"/>'))
        message = str(info.value)
        assert message.startswith(f'line 2, <Goal>: The port with name "goal" and value "{huge}"')
        assert message.endswith(f"(Can't convert string [{huge}] to integer)")

    def test_undeclared_port_names_the_known_ones(self) -> None:
        with pytest.raises(aiobt.PortError, match=r"port with name \[gaol\].*its ports: goal"):
            factory_with(Goal=Goal).create_tree_from_text(wrap('<Goal gaol="1"/>'))

    def test_unknown_node_suggests_close_ids(self) -> None:
        with pytest.raises(aiobt.UnknownNodeError) as info:
            aiobt.BehaviorTreeFactory().create_tree_from_text(
                wrap("<Sequense><AlwaysSuccess/></Sequense>")
            )
        assert "Node not recognized: Sequense" in str(info.value)
        assert "Sequence" in info.value.suggestions

    def test_type_clash_between_ports_sharing_an_entry(self) -> None:
        factory = factory_with(Goal=Goal)
        with pytest.raises(aiobt.PortError, match=r"port \[n\] was initially created with type"):
            factory.create_tree_from_text(
                wrap(
                    '<Sequence><Goal goal="{n}"/><Repeat num_cycles="{n}"><AlwaysSuccess/>'
                    '</Repeat><Sleep msec="{n}"/><Goal color="{n}"/></Sequence>'
                )
            )

    def test_script_syntax_error_names_the_element_with_a_caret(self) -> None:
        with pytest.raises(aiobt.ScriptSyntaxError) as info:
            aiobt.BehaviorTreeFactory().create_tree_from_text(
                wrap('<AlwaysSuccess _skipIf="a +* 2"/>')
            )
        message = str(info.value)
        assert message.startswith('line 1, <AlwaysSuccess> _skipIf="a +* 2": ')
        assert "^" in message


class TestTrees:
    def test_unknown_main_tree(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        factory.register_behavior_tree_from_text(wrap("<AlwaysSuccess/>"))
        with pytest.raises(aiobt.LogicError, match="Can't find a tree with name: Mian"):
            factory.create_tree("Mian")

    def test_two_trees_without_main(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        xml = (
            '<root BTCPP_format="4"><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>'
            '<BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree></root>'
        )
        with pytest.raises(aiobt.LogicError, match="main_tree_to_execute"):
            factory.create_tree_from_text(xml)
        assert factory.create_tree("B").subtrees[0].tree_id == "B"

    def test_subtree_recursion_names_the_cycle(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        with pytest.raises(aiobt.XMLError, match="Main -> A -> Main"):
            factory.create_tree_from_text(
                wrap(
                    '<SubTree ID="A"/>', '<BehaviorTree ID="A"><SubTree ID="Main"/></BehaviorTree>'
                )
            )

    def test_tree_id_may_not_be_a_node_id(self) -> None:
        with pytest.raises(aiobt.XMLError, match="must not use the name of a registered Node"):
            aiobt.BehaviorTreeFactory().register_behavior_tree_from_text(
                '<root BTCPP_format="4"><BehaviorTree ID="Sequence"><AlwaysSuccess/>'
                "</BehaviorTree></root>"
            )

    def test_deep_chain_builds_without_recursion(self) -> None:
        depth = 999
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap("<Inverter>" * depth + "<AlwaysSuccess/>" + "</Inverter>" * depth)
        )
        assert sum(1 for _ in tree.iter_nodes()) == depth + 1

    def test_chain_beyond_the_reader_limit_is_refused_clearly(self) -> None:
        depth = 5000
        with pytest.raises(aiobt.XMLError, match="nesting depth exceeded"):
            aiobt.BehaviorTreeFactory().create_tree_from_text(
                wrap("<Inverter>" * depth + "<AlwaysSuccess/>" + "</Inverter>" * depth)
            )

    async def test_include_is_relative_to_the_including_file(self, tmp_path: Path) -> None:
        (tmp_path / "sub").mkdir()
        (tmp_path / "sub" / "other.xml").write_text(
            '<root BTCPP_format="4"><BehaviorTree ID="Other"><AlwaysFailure/></BehaviorTree></root>'
        )
        main = tmp_path / "main.xml"
        main.write_text(
            '<root BTCPP_format="4" main_tree_to_execute="Main"><include path="sub/other.xml"/>'
            '<BehaviorTree ID="Main"><Inverter><SubTree ID="Other"/></Inverter></BehaviorTree>'
            "</root>"
        )
        tree = aiobt.BehaviorTreeFactory().create_tree_from_file(main)
        assert await run(tree) is SUCCESS

    async def test_subtree_remapping_and_literals(self) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap(
                '<SubTree ID="S" x="{a}" n="41" _autoremap="false"/>',
                '<BehaviorTree ID="S"><Script code="x := x + 1; y := n + 1"/></BehaviorTree>',
            )
        )
        tree.root_blackboard().set("a", 1)
        assert await run(tree) is SUCCESS
        assert tree.root_blackboard().get("a") == 2
        assert "y" not in tree.root_blackboard()
        assert tree.subtrees[1].blackboard.get("y") == 42


class TestSubtreeLiterals:
    """BT.CPP 4.10 types a SubTree literal port: int64, else double, else string."""

    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("41", 41),
            ("-7", -7),
            ("007", 7),
            ("99999999999", 99999999999),
            ("9223372036854775807", 2**63 - 1),
            ("99999999999999999999", 1e20),  # beyond int64: a double, as in BT.CPP 4.10
            ("4.5", 4.5),
            ("1e3", 1000.0),
            ("inf", float("inf")),
            ("1;2", "1;2"),
            ("true", "true"),
            (" 1", " 1"),
            ("1e", "1e"),
        ],
    )
    def test_literal_types(self, text: str, expected: object) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap(
                f'<SubTree ID="S" x="{text}"/>',
                '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>',
            )
        )
        value = tree.subtrees[1].blackboard.get("x")
        assert value == expected
        assert type(value) is type(expected)

    @pytest.mark.parametrize(
        ("text", "shown"),
        [
            ("1e400", "[1e400] (5 characters)"),
            ("-1e400", "[-1e400] (6 characters)"),
            ("1" * 5000, f"[{'1' * 20}...{'1' * 10}] (5000 characters)"),
            ("1" * 5000 + ".5", f"[{'1' * 20}...{'1' * 8}.5] (5002 characters)"),
        ],
        ids=["1e400", "-1e400", "5000-digits", "5000-digits-real"],
    )
    def test_number_beyond_a_double_is_a_located_load_error(self, text: str, shown: str) -> None:
        """Issue 12: a 5,000-digit literal raised Python's bare ValueError. BT.CPP keeps such
        text as a string; aiobt refuses it at load (docs/differences.md)."""
        xml = wrap(
            '<SubTree ID="S"\n x="' + text + '"/>',
            '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>',
        )
        with pytest.raises(aiobt.XMLError) as info:
            aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
        assert str(info.value) == (
            f'line 1: <SubTree ID="S"> port [x]: the number {shown} is beyond the range of a double'
        )


class TestSimpleActions:
    async def test_decorator_forms_and_sync_functions(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        seen: list[int] = []

        @factory.action("Say", ports=[input_port("n", int)])
        def say(node: Any) -> bool:
            seen.append(node.get_input("n"))
            return True

        @factory.condition("Ready")
        def ready(node: Any) -> bool:
            return bool(node.config.blackboard.get("ready"))

        tree = factory.create_tree_from_text(wrap('<Sequence><Ready/><Say n="3"/></Sequence>'))
        tree.root_blackboard().set("ready", True)
        assert await run(tree) is SUCCESS
        assert seen == [3]

    async def test_async_condition(self) -> None:
        factory = aiobt.BehaviorTreeFactory()

        @factory.condition("Remote")
        async def remote(node: Any) -> bool:
            await anyio.lowlevel.checkpoint()
            return False

        tree = factory.create_tree_from_text(wrap("<Remote/>"))
        assert await tree.run() is FAILURE

    async def test_an_object_with_an_async_call_is_a_coroutine_action(self) -> None:
        """Registered by what calling it does: an instance whose ``__call__`` is an
        ``async def`` is awaited, as a ``functools.partial`` of one is."""
        import functools

        class Drive:
            def __init__(self) -> None:
                self.calls = 0

            async def __call__(self, node: Any) -> bool:
                await anyio.lowlevel.checkpoint()
                self.calls += 1
                return True

        async def reach(node: Any, target: str) -> bool:
            await anyio.lowlevel.checkpoint()
            return target == "dock"

        drive = Drive()
        factory = aiobt.BehaviorTreeFactory()
        factory.register_simple_action("Drive", drive)
        factory.register_simple_condition("Reach", functools.partial(reach, target="dock"))
        tree = factory.create_tree_from_text(wrap("<Sequence><Drive/><Reach/></Sequence>"))
        assert [type(node).__name__ for node in tree.iter_nodes()][1:] == [
            "CoroActionNode",
            "CoroActionNode",
        ]
        assert await tree.run() is SUCCESS
        assert drive.calls == 1

    def test_an_async_generator_function_is_refused(self) -> None:
        async def yields(node: Any) -> Any:
            yield True

        factory = aiobt.BehaviorTreeFactory()
        with pytest.raises(aiobt.RegistrationError) as raised:
            factory.register_simple_action("Yields", yields)
        assert str(raised.value) == (
            f"Yields: {yields!r} is an async generator function (it yields): an action or "
            "condition is a def or an async def that returns its result"
        )

    async def test_a_plain_function_returning_a_coroutine_is_an_error_naming_it(
        self, recwarn: pytest.WarningsRecorder
    ) -> None:
        """A ``def`` (a lambda, a decorator's wrapper) that returns a coroutine: the error
        says what to register instead, and the coroutine is closed, without asyncio's
        "never awaited" warning on top."""

        async def work() -> bool:
            return True

        factory = aiobt.BehaviorTreeFactory()
        factory.register_simple_action("Work", lambda node: work())
        tree = factory.create_tree_from_text(wrap("<Sequence><Work/></Sequence>"))
        with pytest.raises(aiobt.NodeExecutionError) as raised:
            await run(tree)
        assert str(raised.value) == (
            "Exception in node 'Work::2' [Work]: node 'Work::2' returned an awaitable "
            "(coroutine) from a plain function: register an async def (or an object whose "
            "__call__ is one) to have it awaited as a coroutine action"
        )
        import gc

        gc.collect()
        assert not [w for w in recwarn.list if "never awaited" in str(w.message)]

    async def test_sync_action_returning_running_is_an_error(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        factory.register_simple_action("Bad", lambda node: RUNNING)
        tree = factory.create_tree_from_text(wrap("<Sequence><Bad/></Sequence>"))
        with pytest.raises(
            aiobt.NodeExecutionError, match="SyncActionNode MUST never return RUNNING"
        ):
            await run(tree)
