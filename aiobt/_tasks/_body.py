"""The task body every coroutine action runs in: ``action_body`` enters the run's cancel
scope itself; ``ScopelessBody`` (asyncio) leaves that to a halt, which creates the
scope only then (``_asyncio.py``): most actions are never halted, and entering and leaving
an anyio scope costs more than the task itself."""

from __future__ import annotations

__all__ = ("ScopelessBody", "action_body")

import asyncio
import collections.abc
from collections.abc import Callable, Coroutine, Generator
from typing import Any

import anyio

from ._base import ActionRun


class _Forward:
    """Awaits the action's coroutine one step at a time, to see two things a plain ``await``
    hides: the end of its first step (the tick that started it may be waiting for that),
    and a cancellation thrown into a coroutine the tree has given up on, which then has its
    coroutine closed instead of ignoring one more cancellation (docs/design.md, "Halt
    timeout")."""

    __slots__ = ("_coro", "_run")

    def __init__(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        self._run = run
        self._coro = coro

    def __await__(self) -> Generator[Any, Any, object]:
        coro = self._coro
        run = self._run
        try:
            yielded = coro.send(None)
        except StopIteration as stop:
            return stop.value
        run.first_step_done()
        send = coro.send
        while True:
            try:
                sent = yield yielded
            except GeneratorExit:  # noqa: PERF203 - one step per iteration is the point
                coro.close()
                raise
            except BaseException as exc:
                if run.given_up and _is_halt(run, exc):
                    _abandon(run, coro)
                    return None
                try:
                    yielded = coro.throw(exc)
                except StopIteration as stop:
                    return stop.value
            else:
                if run.given_up and _is_halt(run, getattr(sent, "error", None)):
                    _abandon(run, coro)
                    return None
                try:
                    yielded = send(sent)
                except StopIteration as stop:
                    return stop.value
                except BaseException:
                    # A trio outcome holds the exception, whose traceback holds this frame:
                    # kept, it would make a cycle that keeps the tree for the collector.
                    del sent
                    raise


def _is_halt(run: ActionRun, exc: object) -> bool:
    """Whether ``exc`` is the cancellation of the run's own scope (the tree's halt), not one
    of the action's own scopes (a timeout inside a shielded cleanup). asyncio throws it in,
    with anyio's message ending in the reason given to ``cancel()``; trio sends a waiting
    task an ``Error`` outcome holding ``Cancelled``, whose ``reason`` is that reason."""
    if not isinstance(exc, anyio.get_cancelled_exc_class()):
        return False
    marker = run.cancel_reason
    if getattr(exc, "reason", None) == marker:
        return True
    args = exc.args
    return bool(args) and isinstance(args[0], str) and args[0].endswith(marker)


def _is_own_halt(run: ActionRun, exc: BaseException) -> bool:
    """Whether a cancellation that ends the task is the run's halt: the halt's own, or one
    raised while handling it (code that catches a cancellation and raises a new one), as
    anyio's scope sees it."""
    seen: BaseException | None = exc
    while isinstance(seen, asyncio.CancelledError):
        if _is_halt(run, seen):
            return True
        seen = seen.__context__
    return False


def _abandon(run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
    """Close a coroutine that outlived its halt timeout: its ``finally`` blocks run (an
    ``await`` in them fails), then the task ends."""
    run.abandoned = True
    try:
        coro.close()
    except Exception as exc:  # "coroutine ignored GeneratorExit", or its finally raised
        if run.error is None:
            run.error = exc


async def action_body(
    run: ActionRun,
    coro: Coroutine[Any, Any, object],
    new_scope: Callable[[], Any] = anyio.CancelScope,
) -> None:
    """Run the action in its own cancel scope and keep how it ended on ``run``.

    ``new_scope`` makes that scope: anyio's, or on trio trio's own (what anyio's wraps)."""
    try:
        if _halted_before_start(run, coro):
            return
        with new_scope() as scope:
            run.scope = scope
            run.value = await _Forward(run, coro)
        if scope.cancelled_caught or run.halted:
            run.value = None
    except Exception as exc:
        run.error = exc
    except BaseException as exc:
        if isinstance(exc, anyio.get_cancelled_exc_class()):
            # Cancelled from outside (the caller's scope, the scope exit): no result.
            run.interrupted = True
            raise
        _keep_fatal(run, exc)
    finally:
        run.scope = None
        run.finish()


class ScopelessBody(collections.abc.Coroutine):  # type: ignore[type-arg]
    """The task of an asyncio action whose scope a halt creates: ``action_body`` and
    ``_Forward`` in one object the task drives itself (one object and one Python frame per
    step instead of three). The halt's cancellation, which the scope would have caught,
    ends the run here as halted.

    ``first_step()`` may take the first step before the task does (3.11's eager start):
    the task's first ``send`` then hands it what that step yielded."""

    __slots__ = ("_coro", "_error", "_first", "_prestepped", "_run")

    def __init__(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        self._run = run
        self._coro = coro
        self._prestepped = False
        self._first: object = None
        self._error: BaseException | None = None

    def first_step(self) -> None:
        """The first step, outside the task's own first step (which is then a no-op)."""
        try:
            self._first = self.send(None)
        except StopIteration:
            pass  # the run has ended: the task's first send ends it too
        except BaseException as exc:  # a native cancellation: the task raises it
            self._error = exc
        self._prestepped = True

    def send(self, value: object) -> object:
        if self._prestepped:
            self._prestepped = False
            first, self._first = self._first, None
            error, self._error = self._error, None
            if error is not None:
                raise error
            if self._run.done:
                raise StopIteration
            return first
        run = self._run
        if not run.started:
            if _halted_before_start(run, self._coro):
                run.finish()
                raise StopIteration
            yielded = self._step(None, None)
            run.first_step_done()
            return yielded
        return self._step(value, None)

    def throw(self, typ: Any, val: Any = None, tb: Any = None) -> object:
        exc = typ if val is None and isinstance(typ, BaseException) else val
        if not isinstance(exc, BaseException):
            exc = typ() if val is None else typ(val)
        self._prestepped = False
        run = self._run
        if run.done:
            raise exc
        if run.given_up and _is_halt(run, exc):
            _abandon(run, self._coro)
            run.finish()
            raise StopIteration
        return self._step(None, exc)

    def close(self) -> None:
        self._coro.close()
        if not self._run.done:
            self._run.finish()

    def __await__(self) -> Generator[Any, Any, None]:
        raise TypeError("ScopelessBody is driven by its task only")

    def _step(self, value: object, exc: BaseException | None) -> object:
        """One step of the action; when it ends, how it ended is kept and the task ends."""
        run = self._run
        try:
            if exc is None:
                return self._coro.send(value)
            return self._coro.throw(exc)
        except StopIteration as stop:
            run.value = None if run.halted else stop.value
        except Exception as error:
            run.error = error
        except asyncio.CancelledError as cancelled:
            if not (run.halted and _is_own_halt(run, cancelled)):
                run.interrupted = True  # cancelled natively, from outside: no result
                run.finish()
                raise
            run.value = None
            # Caught for good: its traceback holds this frame, which holds it (``exc``), a
            # cycle that would keep the action's tree for the garbage collector.
            cancelled.__traceback__ = None
        except BaseException as fatal:
            _keep_fatal(run, fatal)
        run.finish()
        raise StopIteration


def _halted_before_start(run: ActionRun, coro: Coroutine[Any, Any, object]) -> bool:
    """A task halted before it took its first step (trio, 3.10) never runs its action."""
    if run.halted:
        coro.close()
        return True
    return False


def _keep_fatal(run: ActionRun, exc: BaseException) -> None:
    """KeyboardInterrupt, SystemExit: kept for the tree, which halts everything, then
    raises it as it is; raising it here would end the event loop or leave an exception
    group."""
    run.fatal = exc
