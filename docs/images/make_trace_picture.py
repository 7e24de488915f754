"""Draw docs/images/chrome_trace.svg: the Chrome trace of an example run, as Perfetto shows it
(a row per node, a bar per RUNNING period, a tick per instant), so the docs carry a picture
without a browser. Run: ``.venv/bin/python docs/images/make_trace_picture.py``."""

from __future__ import annotations

import json
import sys
import tempfile
from html import escape
from pathlib import Path

import anyio

import aiobt
from aiobt.loggers import ChromeTraceLogger

XML = """
<root BTCPP_format="4">
  <BehaviorTree ID="Mission">
    <Sequence name="mission">
      <Script code="attempts := 0"/>
      <Fallback name="dock">
        <Timeout msec="120"><Drive name="drive_fast" seconds="0.3"/></Timeout>
        <Drive name="drive_slow" seconds="0.15"/>
      </Fallback>
      <Parallel name="inspect" success_count="2">
        <Drive name="scan" seconds="0.1"/>
        <Drive name="photo" seconds="0.05"/>
      </Parallel>
    </Sequence>
  </BehaviorTree>
</root>
"""
COLOURS = {"SUCCESS": "#3c9d4b", "FAILURE": "#c9443a", "IDLE": "#9a9a9a", "RUNNING": "#e8a33c"}


async def record(path: Path) -> None:
    factory = aiobt.BehaviorTreeFactory()

    @factory.action("Drive", ports=[aiobt.input_port("seconds", float)])
    async def drive(node: aiobt.TreeNode) -> bool:
        await anyio.sleep(node.get_input("seconds"))
        return True

    tree = factory.create_tree_from_text(XML)
    with ChromeTraceLogger(tree, path):
        await tree.run()


def draw(trace: list[dict[str, object]]) -> str:
    names = {e["tid"]: e["args"]["name"] for e in trace if e.get("ph") == "M" and e.get("name") == "thread_name"}  # type: ignore[index]
    rows = sorted(names)
    end = max(float(e.get("ts", 0)) + float(e.get("dur", 0)) for e in trace)  # type: ignore[arg-type]
    left, width, height = 190, 620, 22
    scale = width / end
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{left + width + 20}" '
        f'height="{len(rows) * height + 40}" font-family="sans-serif" font-size="12">',
        '<rect width="100%" height="100%" fill="white"/>',
    ]
    for index, tid in enumerate(rows):
        y = 20 + index * height
        out.append(f'<text x="8" y="{y + 15}">{escape(str(names[tid]))}</text>')
        out.append(f'<line x1="{left}" y1="{y + height}" x2="{left + width}" y2="{y + height}" stroke="#eee"/>')
    for event in trace:
        if event.get("ph") not in ("X", "i"):
            continue
        y = 20 + rows.index(event["tid"]) * height
        x = left + float(event["ts"]) * scale  # type: ignore[arg-type]
        colour = COLOURS.get(str(event["args"]["status"]), "#555")  # type: ignore[index]
        if event["ph"] == "X":
            w = max(2.0, float(event["dur"]) * scale)  # type: ignore[arg-type]
            out.append(f'<rect x="{x:.1f}" y="{y + 4}" width="{w:.1f}" height="{height - 8}" fill="{colour}" rx="2"/>')
        else:
            out.append(f'<rect x="{x:.1f}" y="{y + 2}" width="2" height="{height - 4}" fill="{colour}"/>')
    out.append(f'<text x="{left}" y="{len(rows) * height + 35}" fill="#666">0 ms</text>')
    out.append(f'<text x="{left + width - 50}" y="{len(rows) * height + 35}" fill="#666">{end / 1000:.0f} ms</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main(target: Path) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "run.json"
        anyio.run(record, path)
        trace = json.loads(path.read_text())
    target.write_text(draw(trace))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("chrome_trace.svg"))
