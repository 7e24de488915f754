"""TestNode and TestNodeConfig: a configurable stand-in for any node, what substitution rules
build (BT.CPP include/behaviortree_cpp/actions/test_node.h, src/actions/test_node.cpp)."""

from __future__ import annotations

__all__ = ("TestNode", "TestNodeConfig")

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import ClassVar

from ...errors import LogicError, ScriptError
from ...script import CompiledScript, parse_script
from ...status import NodeStatus
from ..tree_node import NodeConfig
from ._timer_action import TimerActionNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


@dataclass
class TestNodeConfig:
    """What a ``TestNode`` does (BT.CPP ``TestNodeConfig``, same fields).

    Attributes:
        return_status: the status it completes with (RUNNING, SUCCESS, FAILURE or SKIPPED).
        return_status_script: a script evaluated on completion whose value is the status;
            it may name the statuses (``SUCCESS``, ``FAILURE``...); it takes precedence over
            ``return_status``.
        async_delay: milliseconds RUNNING before completing (on the tree's timers, so on
            virtual time in tests); 0 completes in the tick that starts it.
        success_script: run on completion with SUCCESS.
        failure_script: run on completion with FAILURE.
        post_script: run on every completion (not when halted), after the two above.
        complete_func: called on completion for the status; takes precedence over both.
    """

    __test__: ClassVar[bool] = False  # not a pytest test class, whatever its name

    return_status: NodeStatus = SUCCESS
    return_status_script: str = ""
    async_delay: float = 0
    success_script: str = ""
    failure_script: str = ""
    post_script: str = ""
    complete_func: Callable[[], NodeStatus] | None = None


def _check_status(
    status: object, source: str, error: type[LogicError] | type[ScriptError] = ScriptError
) -> NodeStatus:
    if isinstance(status, NodeStatus) and status is not IDLE:
        return status
    raise error(f"TestNode {source} resolved to invalid status ({status!r})")


def _compile(code: str) -> CompiledScript | None:
    return parse_script(code) if code.strip() else None


class TestNode(TimerActionNode):
    """Completes with the configured status, now or after ``async_delay`` milliseconds,
    running the configured scripts.

    - ``async_delay <= 0`` -> completes in the tick that starts it;
    - otherwise RUNNING; a timer on the tree's event loop wakes the tree when the delay is
      over and the next tick completes;
    - completion: the status is ``complete_func()``, else the value of
      ``return_status_script``, else ``return_status``; then ``success_script`` or
      ``failure_script``, then ``post_script``.

    Its registration ID is ``TestNode`` (so ``write_tree_to_xml`` shows it as such, as
    BT.CPP does).

    Halt: cancels the timer; the scripts do not run.

    Raises (when built):
        LogicError: ``return_status`` is IDLE.
        ScriptSyntaxError: a script does not parse.

    Raises (when ticked):
        ScriptError: a script fails, or the completion status is IDLE or not a status.
    """

    __test__: ClassVar[bool] = False  # not a pytest test class, whatever its name

    def __init__(self, name: str, config: NodeConfig, test_config: TestNodeConfig) -> None:
        super().__init__(name, config)
        self.test_config = test_config
        if not test_config.return_status_script.strip():
            _check_status(test_config.return_status, "return_status", LogicError)
        self._status_script = _compile(test_config.return_status_script)
        self._success_script = _compile(test_config.success_script)
        self._failure_script = _compile(test_config.failure_script)
        self._post_script = _compile(test_config.post_script)

    def on_start(self) -> NodeStatus:
        delay = self.test_config.async_delay
        if delay <= 0:
            return self._complete()
        return self._start_timer(delay / 1000.0)

    def on_running(self) -> NodeStatus:
        return self._complete() if self._timer_fired() else RUNNING

    def _status_enums(self) -> Mapping[str, int]:
        """The node's enums, and the status names (for ``return_status_script`` only, so
        that an entry named ``SUCCESS`` is not shadowed in the other scripts)."""
        return {**self.config.enums, **{status.name: int(status) for status in NodeStatus}}

    def _scripted_status(self, script: CompiledScript) -> NodeStatus:
        value = script(self.config.blackboard, self._status_enums())
        if isinstance(value, str):
            try:
                return _check_status(NodeStatus[value.strip()], "return_status_script")
            except KeyError:
                pass
        elif (
            isinstance(value, (int, float))
            and not isinstance(value, bool)
            and float(value).is_integer()
            and int(value) in NodeStatus._value2member_map_
        ):
            return _check_status(NodeStatus(int(value)), "return_status_script")
        raise ScriptError(
            f"TestNode '{self.full_path}': return_status_script must give a status "
            f"(RUNNING, SUCCESS, FAILURE, SKIPPED), not {value!r}"
        )

    def _complete(self) -> NodeStatus:
        config = self.test_config
        if config.complete_func is not None:
            status = config.complete_func()
        elif self._status_script is not None:
            status = self._scripted_status(self._status_script)
        else:
            status = config.return_status
        status = _check_status(status, "completion")
        bb, enums = self.config.blackboard, self.config.enums
        if status is SUCCESS and self._success_script is not None:
            self._success_script(bb, enums)
        elif status is FAILURE and self._failure_script is not None:
            self._failure_script(bb, enums)
        if self._post_script is not None:
            self._post_script(bb, enums)
        return status
