"""The millisecond port of Timeout and Delay: BT.CPP declares it ``unsigned``."""

from __future__ import annotations

__all__ = ("MsecPort",)

from ...convert import convert_from_string
from ...errors import BlackboardError, PortError
from ...ports import blackboard_key
from ..tree_node import NodeConfig, TreeNode


class MsecPort:
    """Checks a literal when the tree is created (a negative one fails the load, as for
    BT.CPP's unsigned port) and reads the value on each tick, once only when it is a
    literal (it cannot change)."""

    __slots__ = ("_fixed", "_missing", "_port", "_value")

    def __init__(self, config: NodeConfig, port: str, owner: str) -> None:
        self._port = port
        #: BT.CPP's message when the port cannot be read, e.g. "... in TimeoutNode".
        self._missing = f"Missing parameter [{port}] in {owner}"
        self._value: int | None = None
        text = config.input_ports.get(port)
        self._fixed = text is not None and blackboard_key(port, text) is None
        if self._fixed and text is not None:
            try:
                value = convert_from_string(text, int)
            except ValueError:
                return  # the builder reports literals that are not integers
            if isinstance(value, int) and value < 0:
                raise PortError(
                    f'The port with name "{port}" and value "{text}" can not be converted '
                    "to unsigned int"
                )

    def read(self, node: TreeNode) -> int:
        value = self._value
        if value is not None:
            return value
        try:
            msec: int = node.get_input(self._port)
        except BlackboardError:
            msec = -1
        if msec < 0:
            raise BlackboardError(self._missing, self._port)
        if self._fixed:
            self._value = msec
        return msec
