"""The documentation stands on its own: every link and path it gives is inside the repository
(a fresh clone has no ``../shared`` beside it), and the README starts with the two commands
that work on a fresh machine."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

PROJECT = Path(__file__).resolve().parents[1]
DOCS = sorted(
    [
        PROJECT / "README.md",
        PROJECT / "CHANGELOG.md",
        *(PROJECT / "docs").glob("*.md"),
        *(PROJECT / "examples").rglob("*.md"),
        *(PROJECT / "tests" / "conformance").glob("*.md"),
    ]
)
_LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("doc", DOCS, ids=[str(d.relative_to(PROJECT)) for d in DOCS])
def test_links_stay_inside_the_repository(doc: Path) -> None:
    text = doc.read_text()
    assert "../shared" not in text
    for target in _LINK.findall(text):
        if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
            continue
        resolved = (doc.parent / target).resolve()
        assert resolved.is_relative_to(PROJECT), f"{doc.name}: {target} is outside"
        assert resolved.exists(), f"{doc.name}: {target} does not exist"


def test_readme_starts_with_make_demo_and_make_test() -> None:
    lines = (PROJECT / "README.md").read_text().splitlines()
    block = lines[lines.index("```") + 1 :]
    commands = [line.split("#")[0].strip() for line in block[: block.index("```")]]
    assert commands == ["make demo", "make test"]
