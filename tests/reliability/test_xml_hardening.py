"""Hostile XML through the factory: entity expansion, external entities and DTDs, includes
escaping their root. Each is refused with a clear ``XMLError`` and reads nothing.

"Reads nothing" is proved, not assumed:

* files named by a DTD or an entity are FIFOs: libxml2 opening one would block until a
  writer comes, so a load that returns at once never opened it, and a non-blocking writer
  afterwards finds no reader;
* URLs point to a listening socket of the test: no connection ever reaches it;
* ``<include>`` targets are read by Python, so ``open``/``os.open`` are patched to fail the
  test when anything outside the include root is opened; their content is a canary string
  that must appear nowhere in the error (message, args, chain, traceback).
"""

from __future__ import annotations

import builtins
import errno
import io
import os
import socket
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt.xml.reader import ReaderLimits
from tests.parse_guard import refused_before_parsing

from ._support import wrap

CANARY = "CANARY-7f3a9c-must-never-be-read"
_DTD_REFUSED = "DTDs and entity declarations are not allowed"

needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
needs_symlinks = pytest.mark.skipif(not hasattr(os, "symlink"), reason="needs symlinks")


def everything_said(error: BaseException) -> str:
    """All the text an error carries: message, repr, args, its chain and its traceback."""
    parts = ["".join(traceback.format_exception(error)), repr(error.args)]
    current: BaseException | None = error
    while current is not None:
        parts += [str(current), repr(current), repr(vars(current))]
        current = current.__cause__ or current.__context__
    return "\n".join(parts)


def load_text(xml: str, **factory_args: Any) -> aiobt.XMLError:
    """Load ``xml`` and return the XMLError it must raise."""
    with pytest.raises(aiobt.XMLError) as info:
        aiobt.BehaviorTreeFactory(**factory_args).create_tree_from_text(xml)
    return info.value


def in_thread(action: Callable[[], object], unblock: Callable[[], None]) -> BaseException:
    """Run ``action`` in a thread and return what it raised; if it blocks (it opened a
    FIFO), call ``unblock`` so the thread can end, and fail."""
    outcome: list[BaseException | None] = []

    def attempt() -> None:
        try:
            action()
        except BaseException as exc:  # handed to the test's thread
            outcome.append(exc)
        else:
            outcome.append(None)

    worker = threading.Thread(target=attempt, daemon=True)
    worker.start()
    worker.join(timeout=10)  # a hang guard: a load that opens nothing takes milliseconds
    if worker.is_alive():
        unblock()
        worker.join(timeout=5)
        pytest.fail("the loader blocked opening a FIFO: it tried to read the file")
    (error,) = outcome
    assert error is not None, "the document loaded"
    return error


def unblock_fifo(fifo: Path) -> Callable[[], None]:
    def unblock() -> None:
        with open(fifo, "wb"):
            pass

    return unblock


def assert_no_reader(fifo: Path) -> None:
    """No one holds ``fifo`` open for reading: a non-blocking writer gets ENXIO."""
    try:
        fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
    except OSError as exc:
        assert exc.errno == errno.ENXIO
    else:
        os.close(fd)
        pytest.fail(f"{fifo} is held open by a reader")


# --------------------------------------------------------------------------------------------
# Entities and DTDs


def test_billion_laughs_is_refused_before_any_expansion() -> None:
    entities = "".join(f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10))
    xml = f'<?xml version="1.0"?>\n<!DOCTYPE root [<!ENTITY lol0 "lol">{entities}]>\n' + wrap(
        '<SetBlackboard value="&lol9;" output_key="{out}"/>'
    )
    with refused_before_parsing():  # 10^9 "lol"s were never built
        error = load_text(xml)
    assert _DTD_REFUSED in str(error)
    assert error.line == 2


def test_quadratic_blowup_is_refused() -> None:
    big = "x" * 100_000
    xml = f'<!DOCTYPE root [<!ENTITY a "{big}">]>' + wrap(
        '<SetBlackboard value="' + "&a;" * 10_000 + '" output_key="{out}"/>'
    )
    with refused_before_parsing():  # 10,000 copies of 100 kB were never made
        error = load_text(xml)
    assert _DTD_REFUSED in str(error)
    assert error.line == 1


def test_undeclared_entity_without_a_dtd_is_a_syntax_error() -> None:
    error = load_text(wrap('<SetBlackboard value="&lol9;" output_key="{out}"/>'))
    assert "Error parsing the XML" in str(error)
    assert "lol9" in str(error)


def test_external_entity_file_url_is_refused_and_its_content_never_appears(
    tmp_path: Path,
) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text(CANARY)
    xml = f'<!DOCTYPE root [<!ENTITY x SYSTEM "file://{secret}">]>' + wrap(
        '<SetBlackboard value="&x;" output_key="{out}"/>'
    )
    error = load_text(xml)
    assert _DTD_REFUSED in str(error)
    assert CANARY not in everything_said(error)


@needs_fifo
@pytest.mark.parametrize(
    "doctype",
    [
        '<!DOCTYPE root [<!ENTITY x SYSTEM "file://{path}">]>',
        '<!DOCTYPE root [<!ENTITY x SYSTEM "{path}">]>',
        '<!DOCTYPE root [<!ENTITY % p SYSTEM "file://{path}"> %p;]>',
        '<!DOCTYPE root SYSTEM "file://{path}">',
        '<!DOCTYPE root PUBLIC "-//A//B" "file://{path}">',
        '<?xml version="1.0"?>\n<!-- c -->\n<?pi x?>\n<!DOCTYPE root SYSTEM "{path}">',
    ],
    ids=["entity-url", "entity-path", "parameter-entity", "dtd", "public-dtd", "after-prolog"],
)
def test_external_dtd_or_entity_file_is_never_opened(tmp_path: Path, doctype: str) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    xml = doctype.format(path=fifo) + wrap('<SetBlackboard value="&x;" output_key="{out}"/>')
    error = in_thread(
        lambda: aiobt.BehaviorTreeFactory().create_tree_from_text(xml), unblock_fifo(fifo)
    )
    assert isinstance(error, aiobt.XMLError), repr(error)
    assert _DTD_REFUSED in str(error)
    assert_no_reader(fifo)


@pytest.fixture
def listener() -> Iterator[socket.socket]:
    """A listening TCP socket on 127.0.0.1: any connection attempt would be queued there."""
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.setblocking(False)
    try:
        yield server
    finally:
        server.close()


def assert_never_connected(server: socket.socket) -> None:
    time.sleep(0.05)
    with pytest.raises(BlockingIOError):
        connection, _ = server.accept()
        connection.close()


@pytest.mark.parametrize(
    "doctype",
    [
        '<!DOCTYPE root SYSTEM "{url}">',
        '<!DOCTYPE root PUBLIC "-//A//B" "{url}">',
        '<!DOCTYPE root [<!ENTITY x SYSTEM "{url}">]>',
        '<!DOCTYPE root [<!ENTITY % p SYSTEM "{url}"> %p;]>',
    ],
    ids=["dtd", "public-dtd", "entity", "parameter-entity"],
)
def test_external_dtd_over_http_is_refused_without_a_connection(
    listener: socket.socket, doctype: str
) -> None:
    port = listener.getsockname()[1]
    for url in (f"http://127.0.0.1:{port}/x.dtd", "http://127.0.0.1:1/x.dtd"):
        with refused_before_parsing():  # only the parser could fetch the URL
            error = load_text(
                doctype.format(url=url) + wrap('<SetBlackboard value="&x;" output_key="{out}"/>')
            )
        assert _DTD_REFUSED in str(error)
    assert_never_connected(listener)


@needs_fifo
def test_xinclude_is_not_processed(tmp_path: Path) -> None:
    """``xi:include`` is an element like any other: nothing is fetched."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    xml = (
        '<root BTCPP_format="4" xmlns:xi="http://www.w3.org/2001/XInclude">'
        f'<BehaviorTree ID="Main"><xi:include href="file://{fifo}" parse="text"/>'
        "</BehaviorTree></root>"
    )
    error = in_thread(
        lambda: aiobt.BehaviorTreeFactory().create_tree_from_text(xml), unblock_fifo(fifo)
    )
    assert isinstance(error, aiobt.XMLError), repr(error)
    assert_no_reader(fifo)


# --------------------------------------------------------------------------------------------
# Includes


class OpenGuard:
    """Patched over ``open``, ``io.open`` and ``os.open``: opening anything under
    ``forbidden`` is recorded and fails the load with an AssertionError (which the reader
    does not catch); everything else is opened as usual."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, forbidden: Path) -> None:
        self.forbidden = os.path.realpath(forbidden)
        self.touched: list[str] = []
        real_open = builtins.open
        real_os_open = os.open

        def guarded_open(file: Any, *args: Any, **kwargs: Any) -> Any:
            self._check(file)
            return real_open(file, *args, **kwargs)

        def guarded_os_open(path: Any, *args: Any, **kwargs: Any) -> int:
            self._check(path)
            return real_os_open(path, *args, **kwargs)

        monkeypatch.setattr(builtins, "open", guarded_open)
        monkeypatch.setattr(io, "open", guarded_open)
        monkeypatch.setattr(os, "open", guarded_os_open)

    def _check(self, file: object) -> None:
        if isinstance(file, (str, bytes, os.PathLike)):
            real = os.path.realpath(os.fsdecode(file))
            if os.path.commonpath([self.forbidden, real]) == self.forbidden:
                self.touched.append(real)
                raise AssertionError(f"the loader opened {real}")


@pytest.fixture
def layout(tmp_path: Path) -> tuple[Path, Path]:
    """``root/`` (the include root, with ``ok.xml``) and ``outside/secret.xml``, whose
    content is a valid tree holding the canary."""
    root = tmp_path / "root"
    outside = tmp_path / "outside"
    root.mkdir()
    outside.mkdir()
    (root / "ok.xml").write_text(wrap("<AlwaysSuccess/>", "Ok"))
    (outside / "secret.xml").write_text(wrap(f'<Script name="{CANARY}" code="x:=1"/>', "Secret"))
    return root, outside


def main_with_include(root: Path, path: str) -> Path:
    main = root / "main.xml"
    main.write_text(
        f'<root BTCPP_format="4" main_tree_to_execute="Main"><include path="{path}"/>'
        '<BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree></root>'
    )
    return main


def load_file_refused(main: Path, guard: OpenGuard, **limits: Any) -> aiobt.XMLError:
    factory = aiobt.BehaviorTreeFactory(reader_limits=ReaderLimits(**limits))
    with pytest.raises(aiobt.XMLError) as info:
        factory.create_tree_from_file(main)
    assert guard.touched == []
    assert CANARY not in everything_said(info.value)
    return info.value


def test_include_inside_the_root_loads(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The positive control: the guard lets the include root be read."""
    root, outside = layout
    guard = OpenGuard(monkeypatch, outside)
    tree = aiobt.BehaviorTreeFactory().create_tree_from_file(main_with_include(root, "ok.xml"))
    assert tree.subtrees[0].tree_id == "Main"
    assert guard.touched == []


@pytest.mark.parametrize(
    "path", ["../outside/secret.xml", "./../outside/secret.xml", "sub/../../outside/secret.xml"]
)
def test_include_escaping_with_dotdot_is_refused(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch, path: str
) -> None:
    root, outside = layout
    (root / "sub").mkdir()
    guard = OpenGuard(monkeypatch, outside)
    error = load_file_refused(main_with_include(root, path), guard)
    assert "outside the include root" in str(error)
    assert error.line == 1


@needs_symlinks
def test_include_through_a_symlinked_file_is_refused(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    root, outside = layout
    (root / "link.xml").symlink_to(outside / "secret.xml")
    guard = OpenGuard(monkeypatch, outside)
    error = load_file_refused(main_with_include(root, "link.xml"), guard)
    assert "outside the include root" in str(error)


@needs_symlinks
@pytest.mark.parametrize("path", ["dir/secret.xml", "dir/../outside/secret.xml"])
def test_include_through_a_symlinked_directory_is_refused(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch, path: str
) -> None:
    """``dir`` points outside; ``dir/..`` is resolved by the OS (the parent of the link's
    target), not textually, and still lands outside."""
    root, outside = layout
    (root / "dir").symlink_to(outside, target_is_directory=True)
    guard = OpenGuard(monkeypatch, outside)
    error = load_file_refused(main_with_include(root, path), guard)
    assert "outside the include root" in str(error)


def test_absolute_include_is_refused_by_default(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    root, outside = layout
    guard = OpenGuard(monkeypatch, outside)
    for target in (outside / "secret.xml", root / "ok.xml"):
        error = load_file_refused(main_with_include(root, str(target)), guard)
        assert "Absolute paths are not allowed" in str(error)
        assert "allow_absolute_includes" in str(error)


def test_absolute_include_when_allowed_stays_inside_the_include_root(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    root, outside = layout
    guard = OpenGuard(monkeypatch, outside)
    allowed = ReaderLimits(allow_absolute_includes=True, include_root=root)
    tree = aiobt.BehaviorTreeFactory(reader_limits=allowed).create_tree_from_file(
        main_with_include(root, str(root / "ok.xml"))
    )
    assert tree.subtrees[0].tree_id == "Main"
    error = load_file_refused(
        main_with_include(root, str(outside / "secret.xml")),
        guard,
        allow_absolute_includes=True,
        include_root=root,
    )
    assert "outside the include root" in str(error)


def test_include_from_text_is_confined_to_the_working_directory(
    layout: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    root, outside = layout
    monkeypatch.chdir(root)
    guard = OpenGuard(monkeypatch, outside)
    xml = (
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<include path="../outside/secret.xml"/>'
        '<BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree></root>'
    )
    error = load_text(xml)
    assert "outside the include root" in str(error)
    assert guard.touched == []
    assert CANARY not in everything_said(error)


def test_ros_pkg_include_is_refused(layout: tuple[Path, Path]) -> None:
    root, _ = layout
    main = root / "main.xml"
    main.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<include ros_pkg="pkg" path="ok.xml"/>'
        '<BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree></root>'
    )
    with pytest.raises(aiobt.XMLError, match="ros_pkg"):
        aiobt.BehaviorTreeFactory().create_tree_from_file(main)


@needs_fifo
@pytest.mark.parametrize("where", ["include", "top-file"])
def test_fifo_is_refused_without_blocking(tmp_path: Path, where: str) -> None:
    fifo = tmp_path / "pipe.xml"
    os.mkfifo(fifo)
    target = main_with_include(tmp_path, "pipe.xml") if where == "include" else fifo
    error = in_thread(
        lambda: aiobt.BehaviorTreeFactory().create_tree_from_file(target), unblock_fifo(fifo)
    )
    assert isinstance(error, aiobt.XMLError)
    assert "not a regular file" in str(error)
