"""Tools for testing trees and the code around them, shipped with aiobt (like trio.testing).

* Virtual time: ``run_virtual``, ``VirtualClock``, ``VirtualTimeEventLoop``,
  ``current_virtual_clock``: Sleep, Delay, Timeout and ``anyio.sleep`` take no real time,
  on asyncio and trio.
* Scripted leaves: ``ScriptedAction``, ``ScriptedCoroAction``, ``ScriptedCondition``,
  ``ScriptedSyncAction`` with their ``Counters``, registered by ``register_scripted``.
* Test doubles by substitution: ``TestNodeConfig`` and ``TestNode`` (BT.CPP's), for
  ``factory.add_substitution_rule(filter, TestNodeConfig(...))`` or a JSON file of rules
  (``factory.load_substitution_rule_from_json``); a rule may also name a scripted leaf's ID.
* ``TransitionRecorder``: the ``"NAME PREV->NEW"`` lines of a tree, per call.
* ``wrap_main``: an inline tree body as a whole ``<root BTCPP_format="4">`` document.
* ``explore_cancellation``: cancel a scenario at every interruption point and check that
  nothing is lost (``CancellationViolation`` otherwise).
* The pytest plugin ``aiobt.testing.pytest_plugin`` (loaded automatically) has the fixtures
  ``bt_factory``, ``virtual_clock`` and ``bt_recorder``; see docs/testing.md.
"""

from __future__ import annotations

from ..nodes.actions.test_node import TestNode as TestNode
from ..nodes.actions.test_node import TestNodeConfig as TestNodeConfig
from .clock import VirtualClock as VirtualClock
from .clock import VirtualTimeEventLoop as VirtualTimeEventLoop
from .clock import current_virtual_clock as current_virtual_clock
from .clock import run_virtual as run_virtual
from .explorer import CancellationReport as CancellationReport
from .explorer import CancellationViolation as CancellationViolation
from .explorer import InterruptionPoint as InterruptionPoint
from .explorer import PointResult as PointResult
from .explorer import explore_cancellation as explore_cancellation
from .nodes import Counters as Counters
from .nodes import ScriptedAction as ScriptedAction
from .nodes import ScriptedCondition as ScriptedCondition
from .nodes import ScriptedCoroAction as ScriptedCoroAction
from .nodes import ScriptedNodes as ScriptedNodes
from .nodes import ScriptedSyncAction as ScriptedSyncAction
from .nodes import Step as Step
from .nodes import register_scripted as register_scripted
from .trace import TransitionRecorder as TransitionRecorder
from .xml import MAIN_TREE_ID as MAIN_TREE_ID
from .xml import wrap_main as wrap_main

__all__ = (
    # virtual time
    "VirtualClock",
    "VirtualTimeEventLoop",
    "current_virtual_clock",
    "run_virtual",
    # scripted leaves
    "Counters",
    "ScriptedAction",
    "ScriptedCondition",
    "ScriptedCoroAction",
    "ScriptedNodes",
    "ScriptedSyncAction",
    "Step",
    "register_scripted",
    # test doubles by substitution
    "TestNode",
    "TestNodeConfig",
    # transitions and documents
    "MAIN_TREE_ID",
    "TransitionRecorder",
    "wrap_main",
    # cancellation
    "CancellationReport",
    "CancellationViolation",
    "InterruptionPoint",
    "PointResult",
    "explore_cancellation",
)
