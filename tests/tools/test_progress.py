"""The progress line of ``aiobt run``: what it says, and how a terminal gets it."""

from __future__ import annotations

import io

import anyio

from aiobt import BehaviorTreeFactory, TreeNode
from aiobt.cli._progress import Progress
from aiobt.testing import wrap_main


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


async def test_progress_counts_leaves_and_names_the_running_ones() -> None:
    factory = BehaviorTreeFactory()
    gate = anyio.Event()

    async def wait(node: TreeNode) -> None:
        await gate.wait()

    factory.register_simple_action("Wait", wait)
    xml = "".join(f'<Wait name="w{i}"/>' for i in range(5))
    tree = factory.create_tree_from_text(
        wrap_main(f'<Parallel success_count="5" failure_count="2"><AlwaysFailure/>{xml}</Parallel>')
    )
    stream = _Terminal()
    progress = Progress(tree, stream)
    async with tree:
        await tree.tick_once()
        assert progress.line(1.25) == ("[   1.2 s] running: w0, w1, w2 +2 | 1 finished, 1 failed")
        gate.set()
        await tree.tick_while_running()
    assert progress.line(2.0) == "[   2.0 s] nothing running | 6 finished, 1 failed"
    async with anyio.create_task_group() as group:
        group.start_soon(progress.draw)
        await anyio.sleep(0.05)
        group.cancel_scope.cancel()
    progress.finish()
    assert stream.getvalue().startswith("\r[   0.0 s] nothing running | 6 finished, 1 failed")
    assert stream.getvalue().endswith("\r")
