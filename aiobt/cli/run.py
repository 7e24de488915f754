"""``aiobt run``: run a tree with your nodes; a progress line, the result, the exit status."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
import ipaddress
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import anyio

from ..errors import BehaviorTreeError, LoggerError, LogicError
from ..loggers import FileLogger2, Groot2Publisher, SqliteLogger
from ..loggers.groot2 import DEFAULT_PORT as GROOT_PORT
from ..status import NodeStatus
from ._common import (
    EXIT_ERROR,
    EXIT_FAILURE,
    EXIT_OK,
    EXIT_SKIPPED,
    CommandError,
    add_nodes_argument,
    new_factory,
)
from ._progress import Progress

if TYPE_CHECKING:
    from ..observers.batch import BatchLogger
    from ..tree import Tree

HELP: Final = "run a tree with your nodes"
DESCRIPTION: Final = (
    "Run a tree with the nodes --nodes registers, with a progress line on stderr, and print "
    "the result. Exit status: 0 SUCCESS, 1 FAILURE, 3 SKIPPED, 4 an exception escaped a "
    "node, 2 the tree does not load. --web serves the live viewer while it runs (on "
    "127.0.0.1 unless --host says otherwise). --log writes the run to a .btlog (FileLogger2) "
    "or a SQLite log (.db3, .btdb) for aiobt replay and aiobt stats; --groot serves it to "
    "Groot2 (on 127.0.0.1 unless --groot-host says otherwise)."
)
_EXIT: Final = {NodeStatus.SUCCESS: EXIT_OK, NodeStatus.FAILURE: EXIT_FAILURE}
DEFAULT_PORT: Final = 8765
#: The --log suffixes that get a SqliteLogger (any other one, a FileLogger2).
SQLITE_SUFFIXES: Final = (".db3", ".btdb")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="a BT.CPP 4 XML file")
    add_nodes_argument(parser)
    parser.add_argument("--tree", metavar="ID", help="the tree to run (default: the main tree)")
    parser.add_argument(
        "--backend", choices=("asyncio", "trio"), default="asyncio", help="default: asyncio"
    )
    parser.add_argument(
        "--sleep",
        type=float,
        default=0.01,
        metavar="SECONDS",
        help="polling period for nodes that are polled (tick_while_running); default 0.01",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    parser.add_argument(
        "--reload",
        action="store_true",
        help="when FILE changes, halt the tree and run the new one with the blackboard carried "
        "over (Tree.replace); a file that does not load is reported and the old tree runs on",
    )
    logs = parser.add_argument_group("logs and Groot2")
    logs.add_argument(
        "--log",
        action="append",
        default=[],
        metavar="PATH",
        help="write the run to PATH: a .btlog (FileLogger2) or, for .db3 and .btdb, a SQLite "
        "log (SqliteLogger); may be repeated",
    )
    logs.add_argument(
        "--groot",
        nargs="?",
        type=int,
        const=GROOT_PORT,
        default=None,
        metavar="PORT",
        help=f"serve the run to Groot2 (needs the groot extra): REP on PORT (default "
        f"{GROOT_PORT}), PUB on PORT + 1",
    )
    logs.add_argument(
        "--groot-host",
        default="127.0.0.1",
        metavar="HOST",
        help="address Groot2's sockets bind (default 127.0.0.1; * or anything else exposes them)",
    )
    web = parser.add_argument_group("live viewer (needs the web extra: pip install 'aiobt[web]')")
    web.add_argument("--web", action="store_true", help="serve the live viewer while it runs")
    web.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve it on (default 127.0.0.1; anything else exposes it)",
    )
    web.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help=f"default {DEFAULT_PORT}; 0: any free port"
    )
    web.add_argument(
        "--writable", action="store_true", help="let the page write blackboard entries"
    )
    web.add_argument(
        "--linger",
        type=float,
        default=None,
        metavar="SECONDS",
        help="keep serving this long after the tree ended (default: until interrupted)",
    )


#: How often --reload looks at the file (seconds).
RELOAD_POLL = 0.2


async def _run_reloading(args: argparse.Namespace, tree: Tree) -> NodeStatus:
    """Run ``tree``; each time FILE changes, replace it by the new one (see --reload)."""
    path = Path(args.file)

    def stamp() -> int | None:
        try:
            return path.stat().st_mtime_ns
        except OSError:
            return None

    seen = stamp()
    while True:
        replacement: list[Tree] = []

        async def watch(current: Tree, replacement: list[Tree] = replacement) -> None:
            nonlocal seen
            while True:
                await anyio.sleep(RELOAD_POLL)
                now = stamp()
                if now is None or now == seen:
                    continue
                seen = now
                try:
                    new = _create(args)
                except CommandError as error:
                    print(f"aiobt run: reload refused, the tree runs on: {error}", file=sys.stderr)
                    continue
                replacement.append(new)
                refused = await current.replace(new)  # the run below returns IDLE
                kept = f" (not carried over: {', '.join(refused)})" if refused else ""
                print(f"aiobt run: reloaded {args.file}{kept}", file=sys.stderr, flush=True)
                return

        async with anyio.create_task_group() as group:
            group.start_soon(watch, tree)
            status = await tree.tick_while_running(args.sleep)
            if not replacement:
                group.cancel_scope.cancel()
        if not replacement:
            return status
        tree = replacement[0]


def _create(args: argparse.Namespace) -> Tree:
    factory, _ = new_factory(args.nodes)
    try:
        if args.tree is None:
            return factory.create_tree_from_file(args.file)
        factory.register_behavior_tree_from_file(args.file)
        return factory.create_tree(args.tree)
    except LogicError as error:
        raise CommandError(f"{error} (aiobt validate {args.file} lists every error)") from None


def _warn_if_exposed(option: str, host: str, what: str) -> None:
    try:
        loopback = ipaddress.ip_address(host).is_loopback
    except ValueError:
        loopback = host == "localhost"
    if not loopback:
        print(
            f"aiobt run: warning: {option} {host} serves {what} beyond this machine",
            file=sys.stderr,
        )


def _attach_loggers(tree: Tree, args: argparse.Namespace) -> list[BatchLogger]:
    """The loggers ``--log`` and ``--groot`` ask for, attached to ``tree``.

    Raises:
        CommandError: a log that cannot be created, Groot2's ports that cannot be bound.
    """
    loggers: list[BatchLogger] = []
    try:
        for path in args.log:
            if Path(path).suffix in SQLITE_SUFFIXES:
                loggers.append(SqliteLogger(tree, path))
            else:
                loggers.append(FileLogger2(tree, path))
        if args.groot is not None:
            _warn_if_exposed("--groot-host", args.groot_host, "the tree to Groot2")
            publisher = Groot2Publisher(tree, args.groot, host=args.groot_host)
            loggers.append(publisher)
            print(
                f"groot2: tcp://{args.groot_host}:{args.groot} (PUB :{args.groot + 1})",
                file=sys.stderr,
                flush=True,
            )
    except LoggerError as error:
        for logger in loggers:
            logger.close()
        raise CommandError(str(error)) from None
    return loggers


def _check_web(args: argparse.Namespace) -> None:
    if args.backend != "asyncio":
        raise CommandError("--web serves with uvicorn, which needs --backend asyncio")
    try:
        import uvicorn  # noqa: F401

        from .. import web  # noqa: F401
    except ImportError as error:
        raise CommandError(f"{error}") from None
    _warn_if_exposed("--host", args.host, "the viewer")


async def _serve(
    tree: Tree, args: argparse.Namespace, stopped: anyio.Event, task_status: Any
) -> None:
    """Serve the viewer until cancelled; ``task_status.started(None)`` once it listens, or
    ``started(message)`` and return when it cannot (no exception group to unwrap)."""
    import uvicorn

    from ..web import viewer

    app = viewer(tree, writable=args.writable, title=f"aiobt run {args.file}")
    config = uvicorn.Config(
        app,
        host=args.host,
        port=args.port,
        log_level="warning",
        lifespan="off",
        timeout_graceful_shutdown=1,
    )
    server = uvicorn.Server(config)

    async def serve() -> None:
        try:
            await server.serve()
        except SystemExit:  # uvicorn exits when it cannot bind (it has logged why)
            pass
        finally:
            stopped.set()

    async with anyio.create_task_group() as group:
        group.start_soon(serve)
        with anyio.move_on_after(30):
            while not server.started and not stopped.is_set():  # noqa: ASYNC110 - uvicorn has no event
                await anyio.sleep(0.02)
        if not server.started:
            group.cancel_scope.cancel()
            task_status.started(f"the viewer could not listen on {args.host}:{args.port}")
            return
        port = server.servers[0].sockets[0].getsockname()[1]
        host = f"[{args.host}]" if ":" in args.host else args.host
        print(f"viewer: http://{host}:{port}/", file=sys.stderr, flush=True)
        task_status.started(None)
        try:
            await stopped.wait()
        finally:
            app.close()
            server.should_exit = True


async def _main(
    args: argparse.Namespace, tree: Tree
) -> tuple[NodeStatus | BehaviorTreeError | CommandError, float]:
    # The progress line follows one tree: not with --reload, which replaces it.
    progress = None if args.quiet or args.reload else Progress(tree, sys.stderr)
    server_stopped = anyio.Event()
    async with anyio.create_task_group() as group:
        if args.web:
            failed = await group.start(_serve, tree, args, server_stopped)
            if failed is not None:
                group.cancel_scope.cancel()
                return CommandError(failed), 0.0
        if progress is not None:
            group.start_soon(progress.draw)
        started = time.monotonic()
        try:
            status: NodeStatus | BehaviorTreeError = (
                await _run_reloading(args, tree)
                if args.reload
                else await tree.tick_while_running(args.sleep)
            )
        except BehaviorTreeError as error:  # returned, not raised: no ExceptionGroup
            status = error
        finally:
            elapsed = time.monotonic() - started
            if progress is not None:
                progress.finish()
                progress.close()
        if isinstance(status, BehaviorTreeError):
            group.cancel_scope.cancel()
            return status, elapsed
        print(f"{status.name} ({tree.subtrees[0].tree_id}, {elapsed:.3f} s)", flush=True)
        if args.web and args.linger != 0:
            if args.linger is None:
                print("viewer: still serving; Ctrl-C to stop", file=sys.stderr, flush=True)
            # Until the linger ends, or the server stops (uvicorn handles Ctrl-C itself).
            with anyio.move_on_after(math.inf if args.linger is None else args.linger):
                await server_stopped.wait()
        group.cancel_scope.cancel()
    return status, elapsed


def run(args: argparse.Namespace) -> int:
    if args.reload and (args.web or args.log or args.groot is not None):
        raise CommandError(
            "--reload cannot be combined with --web, --log or --groot: they observe one tree"
        )
    if args.web:
        _check_web(args)
    tree = _create(args)
    loggers = _attach_loggers(tree, args)
    try:
        status, _ = anyio.run(_main, args, tree, backend=args.backend)
    finally:
        for logger in loggers:
            logger.close()
    if isinstance(status, CommandError):
        raise status
    if isinstance(status, BehaviorTreeError):
        print(f"aiobt run: error: {status}", file=sys.stderr)
        return EXIT_ERROR
    return _EXIT.get(status, EXIT_SKIPPED)
