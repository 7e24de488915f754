"""convert_from_string / converter_for / number_to_string (BT.CPP basic_types.cpp, spec §4.10)."""

from __future__ import annotations

import math
from enum import IntEnum

import pytest

from aiobt.convert import (
    convert_from_string,
    converter_for,
    number_to_string,
    parse_double_exact,
    parse_double_prefix,
    parse_int_exact,
    parse_int_prefix,
    register_converter,
)
from aiobt.status import NodeStatus


class Color(IntEnum):
    RED = 1
    GREEN = 2
    BLUE = 3


class TestIntegers:
    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("42", 42),
            ("42abc", 42),
            ("4.5", 4),
            ("0x10", 0),
            ("-7", -7),
            ("007", 7),
            ("9223372036854775807", 2**63 - 1),
            ("-9223372036854775808", -(2**63)),
            ("1e3", 1),
        ],
    )
    def test_int_prefix_converts(self, text: str, expected: int) -> None:
        assert convert_from_string(text, int) == expected

    @pytest.mark.parametrize(
        "text",
        [
            " 42",
            "+7",
            "",
            "abc",
            "-",
            "9223372036854775808",
            "-9223372036854775809",
            "99999999999999999999",
        ],
    )
    def test_int_bad_text_fails(self, text: str) -> None:
        with pytest.raises(ValueError, match=r"^Can't convert string \[.*\] to integer$") as info:
            convert_from_string(text, int)
        assert f"[{text}]" in str(info.value)


class TestDoubles:
    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("1e3", 1000.0),
            (".5", 0.5),
            ("-.5e-1x", -0.05),
            ("1,5", 1.0),
            ("1.", 1.0),
            ("3.14abc", 3.14),
            ("0x10", 0.0),
            ("1e", 1.0),
            ("inf", math.inf),
            ("-inf", -math.inf),
            ("Infinity", math.inf),
            ("INF", math.inf),
            ("1e308", 1e308),
        ],
    )
    def test_double_prefix_converts(self, text: str, expected: float) -> None:
        assert convert_from_string(text, float) == expected

    def test_double_nan_converts(self) -> None:
        value = convert_from_string("nan", float)
        assert isinstance(value, float)
        assert math.isnan(value)

    @pytest.mark.parametrize(
        "text", [" 1", "+1", "", ".", "abc", "e5", "1e400", "-1e400", "1e-400"]
    )
    def test_double_bad_text_fails(self, text: str) -> None:
        with pytest.raises(ValueError, match=r"to double$") as info:
            convert_from_string(text, float)
        assert str(info.value) == f"Can't convert string [{text}] to double"


class TestBool:
    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("0", False),
            ("1", True),
            ("true", True),
            ("True", True),
            ("TRUE", True),
            ("false", False),
            ("False", False),
            ("FALSE", False),
        ],
    )
    def test_bool_exact_words_convert(self, text: str, expected: bool) -> None:
        assert convert_from_string(text, bool) is expected

    @pytest.mark.parametrize("text", ["tRue", "yes", "2", "", " true", "01"])
    def test_bool_other_text_fails(self, text: str) -> None:
        with pytest.raises(ValueError, match=r"invalid bool conversion"):
            convert_from_string(text, bool)


class TestOtherTypes:
    def test_str_is_identity(self) -> None:
        assert convert_from_string(" any text ", str) == " any text "

    @pytest.mark.parametrize("status", list(NodeStatus))
    def test_node_status_names_convert(self, status: NodeStatus) -> None:
        assert convert_from_string(status.name, NodeStatus) is status

    def test_node_status_bad_name_fails(self) -> None:
        with pytest.raises(ValueError, match=r"^Cannot convert this to NodeStatus: success$"):
            convert_from_string("success", NodeStatus)

    @pytest.mark.parametrize(
        ("text", "enums", "expected"),
        [
            ("GREEN", None, Color.GREEN),
            ("CYAN", {"CYAN": 3}, Color.BLUE),
            ("2", None, Color.GREEN),
            ("GREEN", {"GREEN": 3}, Color.GREEN),  # the member name comes first
        ],
    )
    def test_enum_name_scripting_enum_or_integer_converts(
        self, text: str, enums: dict[str, int] | None, expected: Color
    ) -> None:
        assert convert_from_string(text, Color, enums) is expected

    @pytest.mark.parametrize("text", ["PINK", "7", "2x", "", "green"])
    def test_enum_unknown_text_fails(self, text: str) -> None:
        with pytest.raises(ValueError, match=r"to Color$"):
            convert_from_string(text, Color)

    @pytest.mark.parametrize(
        ("text", "target", "expected"),
        [
            ("1;2;3", list[int], [1, 2, 3]),
            ("1.5;2", list[float], [1.5, 2.0]),
            ("a;b;;c;", list[str], ["a", "b", "", "c"]),
            ("", list[int], []),
            ("", list[str], []),
            (";", list[str], [""]),
            ("true;0", list[bool], [True, False]),
            ("json:[1,2]", list[int], [1, 2]),
            ('json:["a","b"]', list[str], ["a", "b"]),
            ("json:[1,2.5]", list[float], [1.0, 2.5]),
        ],
    )
    def test_lists_split_on_semicolons(self, text: str, target: object, expected: object) -> None:
        assert convert_from_string(text, target) == expected

    @pytest.mark.parametrize(
        ("text", "target"),
        [
            ("1;x", list[int]),
            ("1;;2", list[int]),
            ("maybe", list[bool]),
            ("json:[1,", list[int]),
            ('json:["a"]', list[int]),
        ],
    )
    def test_lists_bad_items_fail(self, text: str, target: object) -> None:
        with pytest.raises(ValueError):
            convert_from_string(text, target)

    def test_unknown_type_has_no_converter(self) -> None:
        class Point:
            pass

        assert converter_for(Point) is None
        assert converter_for(None) is None
        with pytest.raises(ValueError, match=r"No string converter for type \[Point\]"):
            convert_from_string("1,2", Point)

    def test_registered_converter_is_used(self) -> None:
        class Point:
            def __init__(self, x: int, y: int) -> None:
                self.x, self.y = x, y

        def parse_point(text: str) -> Point:
            x, y = text.split(";")
            return Point(int(x), int(y))

        register_converter(Point, parse_point)
        point = convert_from_string("1;2", Point)
        assert isinstance(point, Point)
        assert (point.x, point.y) == (1, 2)

    @pytest.mark.parametrize("target", [int, float, bool, str, NodeStatus, Color, list[int]])
    def test_converter_for_known_types_exists(self, target: object) -> None:
        assert converter_for(target) is not None


class TestPrefixParsers:
    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("12x", 12),
            ("x", None),
            ("-", None),
            ("99999999999999999999", None),
            ("0" * 30 + "5x", 5),  # leading zeros do not count towards the 19 digits
            ("-0", 0),
            ("1" * 5000, None),  # beyond Python's int() limit: out of range, no ValueError
        ],
        ids=["12x", "x", "-", "20-digits", "zeros", "-0", "5000-digits"],
    )
    def test_parse_int_prefix(self, text: str, expected: int | None) -> None:
        assert parse_int_prefix(text) == expected

    @pytest.mark.parametrize(
        ("text", "expected"),
        [("-7", -7), ("007", 7), ("7x", None), (" 7", None), ("+7", None), ("", None)],
    )
    def test_parse_int_exact(self, text: str, expected: int | None) -> None:
        assert parse_int_exact(text) == expected

    @pytest.mark.parametrize(
        ("text", "expected"),
        [("1e3", 1000.0), (".5", 0.5), ("inf", math.inf), ("1,5", None), ("1e400", None)],
    )
    def test_parse_double_exact(self, text: str, expected: float | None) -> None:
        assert parse_double_exact(text) == expected

    @pytest.mark.parametrize(
        "target", [int, float, Color, list[int], list[float]], ids=lambda t: str(t)
    )
    def test_5000_digit_text_fails_like_any_bad_text(self, target: object) -> None:
        """Issue 12: Python's own "Exceeds the limit (4300 digits)" must not leak out."""
        with pytest.raises(ValueError, match=r"^Can't convert string \[1111"):
            convert_from_string("1" * 5000, target)
        with pytest.raises(ValueError, match=r"^Can't convert string \[json:\[1111"):
            convert_from_string("json:[" + "1" * 5000 + "]", list[int])

    @pytest.mark.parametrize(
        ("text", "target", "expected"),
        [
            ("json:[1, 2]", list[int], [1, 2]),
            ("json:[1, 2.5]", list[float], [1.0, 2.5]),
            ("json:[2.0]", list[int], None),
            ("json:[9223372036854775808]", list[int], None),
            ("json:[9007199254740993]", list[float], None),  # not exact as a double
        ],
    )
    def test_json_list_items_follow_the_number_rules(
        self, text: str, target: object, expected: list[object] | None
    ) -> None:
        if expected is None:
            with pytest.raises(ValueError, match=r"^Can't convert string \[json:"):
                convert_from_string(text, target)
        else:
            assert convert_from_string(text, target) == expected

    @pytest.mark.parametrize(
        ("text", "expected"), [("1abc", 1.0), (" 1", None), ("true", None), ("1e999", None)]
    )
    def test_parse_double_prefix(self, text: str, expected: float | None) -> None:
        assert parse_double_prefix(text) == expected


class TestNumberToString:
    """Differs from BT.CPP (``%f``): integral floats print without a fraction."""

    @pytest.mark.parametrize(
        ("value", "expected"),
        [
            (3, "3"),
            (-12, "-12"),
            (3.0, "3"),
            (-2.0, "-2"),
            (1.5, "1.5"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e-05, "1e-05"),
            (1e16, "10000000000000000"),
            (math.inf, "inf"),
            (-math.inf, "-inf"),
            (math.nan, "nan"),
            (True, "1"),
            (Color.GREEN, "2"),
            (2**63 - 1, "9223372036854775807"),
        ],
    )
    def test_number_to_string(self, value: float, expected: str) -> None:
        assert number_to_string(value) == expected
