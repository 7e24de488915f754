"""Substitution rules: build another node, or a ``TestNode``, in place of the nodes a filter
matches, when a tree is created (BT.CPP ``BehaviorTreeFactory::addSubstitutionRule``,
``loadSubstitutionRuleFromJSON``; src/bt_factory.cpp).

A filter matches a node when it equals the node's instance name or its registration ID, or
when it matches the node's full path with the wildcards ``*`` (any characters, none
included) and ``?`` (one character), anchored on the whole path::

    factory.add_substitution_rule("mysub/action_*", "TestAction")      # another registered ID
    factory.add_substitution_rule("talk", TestNodeConfig(return_status=FAILURE))

**One winner when several filters match** (BT.CPP takes whichever its ``unordered_map``
yields first), the most specific:

1. a filter equal to the node's full path;
2. a filter equal to its instance name;
3. a filter equal to its registration ID;
4. a wildcard filter matching its full path: the one with the most characters that are not
   wildcards;

and among equals, the rule added first (in a JSON file: the first written).

The JSON file (BT.CPP's ``docs/substitution_sample.json`` format)::

    {
      "TestNodeConfigs": {                      # optional
        "MyTest": {"return_status": "SUCCESS",  # or "return_status_script": "..."
                   "async_delay": 2000,         # milliseconds, optional
                   "success_script": "...", "failure_script": "...", "post_script": "..."}
      },
      "SubstitutionRules": {                    # required
        "mysub/action_*": "TestAction",         # a registered ID...
        "last_action": "MyTest"                 # ...or the name of a TestNodeConfig
      }
    }
"""

from __future__ import annotations

__all__ = (
    "SubstitutionRule",
    "best_rule",
    "parse_substitution_json",
    "wildcards_match",
)

import json
from collections.abc import Mapping
from typing import Any, Final

from .errors import RegistrationError
from .nodes.actions.test_node import TestNodeConfig
from .status import NodeStatus

#: Build this registered ID instead, or a ``TestNode`` with this configuration.
SubstitutionRule = str | TestNodeConfig

_CONFIG_KEYS: Final = (
    "return_status",
    "return_status_script",
    "async_delay",
    "success_script",
    "failure_script",
    "post_script",
)


def wildcards_match(text: str, pattern: str) -> bool:
    """``pattern`` matches the whole of ``text``; ``*`` is any run of characters (even
    none), ``?`` one character (BT.CPP utils/wildcards.hpp). Linear in practice: the classic
    backtracking on the last ``*`` only."""
    t = p = 0
    star = -1
    resume = 0
    while t < len(text):
        if p < len(pattern) and pattern[p] == "*":
            star = p
            resume = t
            p += 1
        elif p < len(pattern) and (pattern[p] == "?" or pattern[p] == text[t]):
            t += 1
            p += 1
        elif star >= 0:
            p = star + 1
            resume += 1
            t = resume
        else:
            return False
    while p < len(pattern) and pattern[p] == "*":
        p += 1
    return p == len(pattern)


def _rank(filter_: str, name: str, registration_id: str, path: str) -> tuple[int, int] | None:
    """How well ``filter_`` matches (smaller is better), or ``None``."""
    if filter_ == path:
        return (0, 0)
    if filter_ == name:
        return (1, 0)
    if filter_ == registration_id:
        return (2, 0)
    if wildcards_match(path, filter_):
        literal = sum(1 for c in filter_ if c not in "*?")
        return (3, -literal)
    return None


def best_rule(
    rules: Mapping[str, SubstitutionRule], name: str, registration_id: str, path: str
) -> tuple[str, SubstitutionRule] | None:
    """The winning ``(filter, rule)`` for a node (see the module docstring), or ``None``.

    ``rules`` is in the order the rules were added.
    """
    best: tuple[tuple[int, int], str] | None = None
    for filter_ in rules:
        rank = _rank(filter_, name, registration_id, path)
        if rank is not None and (best is None or rank < best[0]):
            best = (rank, filter_)
    if best is None:
        return None
    return best[1], rules[best[1]]


def _fail(message: str) -> RegistrationError:
    return RegistrationError(f"load_substitution_rule_from_json: {message}")


def _status(name: str, value: object) -> NodeStatus:
    if isinstance(value, str):
        status = NodeStatus.__members__.get(value.strip())
        if status is not None and status is not NodeStatus.IDLE:
            return status
    raise _fail(
        f'TestNodeConfig [{name}]: "return_status" must be RUNNING, SUCCESS, FAILURE or '
        f"SKIPPED (got {json.dumps(value)})"
    )


def _config(name: str, data: object) -> TestNodeConfig:
    if not isinstance(data, dict):
        raise _fail(f"TestNodeConfig [{name}] must be an object")
    unknown = sorted(set(data) - set(_CONFIG_KEYS))
    if unknown:
        raise _fail(
            f"TestNodeConfig [{name}] has unknown keys {', '.join(repr(k) for k in unknown)} "
            f"(known: {', '.join(_CONFIG_KEYS)})"
        )
    if "return_status" not in data and "return_status_script" not in data:
        raise _fail(f"TestNodeConfig [{name}] must contain return_status or return_status_script")
    config = TestNodeConfig()
    if "return_status" in data:
        config.return_status = _status(name, data["return_status"])
    if "async_delay" in data:
        delay = data["async_delay"]
        if isinstance(delay, bool) or not isinstance(delay, int):
            raise _fail(
                f'TestNodeConfig [{name}]: "async_delay" must be an integer number of '
                f"milliseconds (got {json.dumps(delay)})"
            )
        config.async_delay = delay
    for key in ("return_status_script", "success_script", "failure_script", "post_script"):
        if key in data:
            script = data[key]
            if not isinstance(script, str):
                raise _fail(
                    f'TestNodeConfig [{name}]: "{key}" must be a string (got {json.dumps(script)})'
                )
            setattr(config, key, script)
    return config


def parse_substitution_json(text: str) -> list[tuple[str, SubstitutionRule]]:
    """The rules of a substitution file, in file order (see the module docstring).

    Raises:
        RegistrationError: the text is not JSON, or does not follow the format.
    """
    try:
        data: Any = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _fail(f"not JSON: {exc}") from None
    if not isinstance(data, dict):
        raise _fail("the document must be a JSON object")
    configs_data = data.get("TestNodeConfigs", {})
    if not isinstance(configs_data, dict):
        raise _fail('"TestNodeConfigs" must be an object')
    configs = {name: _config(name, value) for name, value in configs_data.items()}
    if "SubstitutionRules" not in data:
        raise _fail('the key "SubstitutionRules" is missing')
    substitutions = data["SubstitutionRules"]
    if not isinstance(substitutions, dict):
        raise _fail('"SubstitutionRules" must be an object')
    rules: list[tuple[str, SubstitutionRule]] = []
    for filter_, target in substitutions.items():
        if not isinstance(target, str):
            raise _fail(
                f"the rule [{filter_}] must name a TestNodeConfig or a registered ID "
                f"(got {json.dumps(target)})"
            )
        rules.append((filter_, configs.get(target, target)))
    return rules
