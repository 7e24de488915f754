"""The viewer in a real browser: Debian's chromium driven by selenium through the system
chromedriver (no browser is downloaded). What a person sees is asserted: node colours change
as the tree runs, SubTrees fold, several trees share the page, a big tree opens folded.

Skipped, saying why, where chromium or chromedriver is missing (``make test`` installs them
with apt-get when it can). Screenshots are kept in build/test-artifacts/ (or
$AIOBT_TEST_ARTIFACTS); with AIOBT_UPDATE_DOCS=1 the first one also replaces
docs/images/viewer.png.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from aiobt import NodeStatus

from .conftest import WAIT, Gates, serve, web

webdriver = pytest.importorskip("selenium.webdriver")
from selenium.webdriver.chrome.options import Options  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = Path(os.environ.get("AIOBT_TEST_ARTIFACTS", ROOT / "build" / "test-artifacts"))
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1280,760",
)
#: The colours of viewer.css, as the browser computes them.
RUNNING = "rgba(245, 166, 35, 1)"
SUCCESS = "rgba(63, 174, 73, 1)"
IDLE = "rgba(228, 228, 228, 1)"
WAS_SUCCESS = "rgba(191, 229, 195, 1)"

MAIN = """<root BTCPP_format="4" main_tree_to_execute="Patrol">
  <BehaviorTree ID="Patrol">
    <Sequence name="patrol">
      <Script code="speed := 1.5; waypoint := 'dock'"/>
      <Gate name="drive"/>
      <ReactiveFallback>
        <ScriptCondition code="speed &gt; 2"/>
        <SubTree ID="Dock" station="{waypoint}"/>
      </ReactiveFallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock">
    <Sequence><Gate name="align"/><Script code="docked := true"/></Sequence>
  </BehaviorTree>
</root>"""


def _find(name: str) -> str | None:
    return shutil.which(name)


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    if os.environ.get("AIOBT_SKIP_BROWSER"):
        pytest.skip(
            "AIOBT_SKIP_BROWSER is set: CI runs the browser tests once, with the main Python "
            "(they test the page, not the Python version)"
        )
    chromium = _find("chromium") or _find("chromium-browser")
    driver_path = _find("chromedriver")
    if chromium is None or driver_path is None:
        pytest.skip(
            "no chromium and chromedriver on this machine: install Debian's chromium and "
            "chromium-driver (`make test` does so with apt-get when it runs as root)"
        )
    options = Options()
    options.binary_location = chromium
    for flag in FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}")
    driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
    driver.set_page_load_timeout(WAIT)
    try:
        yield driver
    finally:
        driver.quit()


def _row(driver: Any, path: str) -> Any:
    return driver.find_element(By.CSS_SELECTOR, f'.node[data-path="{path}"]')


def _colour(driver: Any, path: str) -> str | None:
    rows = driver.find_elements(By.CSS_SELECTOR, f'.node[data-path="{path}"]')
    if not rows:
        return None
    return str(rows[0].value_of_css_property("background-color"))


def _wait_colour(driver: Any, path: str, colour: str) -> None:
    WebDriverWait(driver, WAIT).until(lambda d: _colour(d, path) == colour)


def _screenshot(driver: Any, name: str) -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    target = ARTIFACTS / name
    driver.save_screenshot(str(target))
    return target


def test_node_colours_follow_the_run(browser: Any) -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with serve(web.viewer(tree, title="Patrol robot"), gates) as served:
        browser.get(served.url)
        WebDriverWait(browser, WAIT).until(lambda d: d.find_elements(By.CSS_SELECTOR, ".node"))
        assert _colour(browser, "drive") == IDLE
        result = served.run(tree)
        _wait_colour(browser, "drive", RUNNING)
        assert _colour(browser, "patrol") == RUNNING
        WebDriverWait(browser, WAIT).until(
            lambda d: "1.5" in d.find_element(By.CSS_SELECTOR, 'tr[data-key="speed"]').text
        )
        served.gates.open("drive")
        _wait_colour(browser, "drive", SUCCESS)
        _wait_colour(browser, "Dock::6/align", RUNNING)
        assert browser.find_element(By.CSS_SELECTOR, ".connection").text == "live"
        shot = _screenshot(browser, "viewer-running.png")
        if os.environ.get("AIOBT_UPDATE_DOCS") == "1":
            shutil.copyfile(shot, ROOT / "docs" / "images" / "viewer.png")
        served.gates.open("align")
        assert result() is NodeStatus.SUCCESS
        # Back to IDLE after the run: the last status stays, faded.
        _wait_colour(browser, "drive", WAS_SUCCESS)
        badge = browser.find_element(By.CSS_SELECTOR, ".status-badge")
        assert badge.text == "IDLE (last: SUCCESS)"
        _screenshot(browser, "viewer-done.png")


def test_several_trees_subtrees_fold_and_writes(browser: Any) -> None:
    gates = Gates()
    factory = gates.factory()
    app = web.viewer(
        factory.create_tree_from_text(MAIN), factory.create_tree("Dock"), writable=True
    )
    with serve(app, gates) as served:
        browser.get(served.url)
        WebDriverWait(browser, WAIT).until(
            lambda d: len(d.find_elements(By.CSS_SELECTOR, "section.tree")) == 2
        )
        labels = [e.text for e in browser.find_elements(By.CSS_SELECTOR, "section.tree .label")]
        assert labels == ["Patrol", "Dock"]
        first = browser.find_element(By.CSS_SELECTOR, 'section.tree[data-tree="0"]')
        assert first.find_elements(By.CSS_SELECTOR, '.node[data-path="Dock::6/align"]')
        _row(browser, "Dock::6").find_element(By.CSS_SELECTOR, ".toggle").click()
        assert not first.find_elements(By.CSS_SELECTOR, '.node[data-path="Dock::6/align"]')
        _row(browser, "Dock::6").find_element(By.CSS_SELECTOR, ".toggle").click()
        assert first.find_elements(By.CSS_SELECTOR, '.node[data-path="Dock::6/align"]')
        form = first.find_element(By.CSS_SELECTOR, "form.write")
        form.find_element(By.NAME, "key").send_keys("battery")
        form.find_element(By.NAME, "value").send_keys("0.75")
        form.find_element(By.CSS_SELECTOR, "button").click()
        WebDriverWait(browser, WAIT).until(
            lambda d: d.find_elements(
                By.CSS_SELECTOR, 'section.tree[data-tree="0"] tr[data-key="battery"]'
            )
        )
        row = first.find_element(By.CSS_SELECTOR, 'tr[data-key="battery"]')
        assert row.find_element(By.CSS_SELECTOR, "td.value").text == "0.75"


def test_a_big_tree_opens_with_its_subtrees_folded(browser: Any) -> None:
    calls = "".join(f'<SubTree ID="Leg" name="leg{i}"/>' for i in range(60))
    legs = "".join(f'<AlwaysSuccess name="step{i}"/>' for i in range(40))
    xml = (
        '<root BTCPP_format="4" main_tree_to_execute="Big">'
        f'<BehaviorTree ID="Big"><Sequence>{calls}</Sequence></BehaviorTree>'
        f'<BehaviorTree ID="Leg"><Sequence>{legs}</Sequence></BehaviorTree></root>'
    )
    gates = Gates()
    with serve(web.viewer(gates.factory().create_tree_from_text(xml)), gates) as served:
        browser.get(served.url)
        WebDriverWait(browser, WAIT).until(lambda d: d.find_elements(By.CSS_SELECTOR, ".node"))
        assert browser.find_element(By.CSS_SELECTOR, ".count").text == "2521 nodes"
        assert len(browser.find_elements(By.CSS_SELECTOR, ".node")) == 61
        browser.find_element(By.CSS_SELECTOR, ".expand-all").click()
        assert len(browser.find_elements(By.CSS_SELECTOR, ".node")) == 2521


def _time_label(driver: Any) -> str:
    return str(driver.find_element(By.CSS_SELECTOR, ".replay .time").text)


def test_replay_slider_colours_the_nodes(browser: Any, tmp_path: Path) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    from .conftest import write_log

    gates = Gates()
    app = web.replay_viewer(write_log(tmp_path / "crafted.btlog"))
    with serve(app, gates) as served:
        browser.get(served.url)
        WebDriverWait(browser, WAIT).until(lambda d: d.find_elements(By.CSS_SELECTOR, ".node"))
        assert _time_label(browser) == "0.000 s / 0.800 s"
        slider = browser.find_element(By.CSS_SELECTOR, "input.timeline")
        width = slider.size["width"]
        # A click at a quarter of the slider: about 0.2 s, "a" RUNNING (0.1 s to 0.4 s).
        ActionChains(browser).move_to_element_with_offset(slider, -width // 4, 0).click().perform()
        _wait_colour(browser, "a", RUNNING)
        assert _colour(browser, "seq") == RUNNING
        assert _colour(browser, "b") == IDLE
        # At about 0.6 s: "a" succeeded, "b" RUNNING.
        ActionChains(browser).move_to_element_with_offset(slider, width // 4, 0).click().perform()
        _wait_colour(browser, "b", RUNNING)
        assert _colour(browser, "a") == SUCCESS
        _screenshot(browser, "viewer-replay.png")
        # Play runs to the end of the log (0.8 s at real speed): all back to IDLE, faded.
        browser.find_element(By.CSS_SELECTOR, "button.play").click()
        WebDriverWait(browser, WAIT).until(lambda d: _time_label(d) == "0.800 s / 0.800 s")
        _wait_colour(browser, "a", WAS_SUCCESS)
        assert browser.find_element(By.CSS_SELECTOR, "button.play").text == "Play"


def test_breakpoint_pauses_the_tree_until_continue(browser: Any) -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with serve(web.viewer(tree, breakpoints=True), gates) as served:
        browser.get(served.url)
        WebDriverWait(browser, WAIT).until(lambda d: d.find_elements(By.CSS_SELECTOR, ".node"))
        _row(browser, "drive").find_element(By.CSS_SELECTOR, ".bp").click()
        WebDriverWait(browser, WAIT).until(
            lambda d: "has-bp" in (_row(d, "drive").get_attribute("class") or "")
        )
        result = served.run(tree)
        WebDriverWait(browser, WAIT).until(
            lambda d: "paused" in (_row(d, "drive").get_attribute("class") or "").split()
        )
        label = browser.find_element(By.CSS_SELECTOR, ".paused-at").text
        assert label == "paused before drive"
        assert _colour(browser, "drive") == IDLE  # not ticked yet
        _screenshot(browser, "viewer-breakpoint.png")
        browser.find_element(By.CSS_SELECTOR, "button.continue").click()
        _wait_colour(browser, "drive", RUNNING)
        # The breakpoint stops each tick of "drive", RUNNING ones too (the tree pauses again
        # at its next tick): removing it lets the tree go on.
        _row(browser, "drive").find_element(By.CSS_SELECTOR, ".bp").click()
        WebDriverWait(browser, WAIT).until(
            lambda d: "has-bp" not in (_row(d, "drive").get_attribute("class") or "")
        )
        WebDriverWait(browser, WAIT).until(
            lambda d: "paused" not in (_row(d, "drive").get_attribute("class") or "").split()
        )
        assert browser.find_element(By.CSS_SELECTOR, ".paused-at").text == ""
        served.gates.open("drive")
        served.gates.open("align")
        assert result() is NodeStatus.SUCCESS


def test_no_breakpoint_controls_without_the_permission(browser: Any) -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with serve(web.viewer(tree), gates) as served:
        browser.get(served.url)
        WebDriverWait(browser, WAIT).until(lambda d: d.find_elements(By.CSS_SELECTOR, ".node"))
        assert not browser.find_elements(By.CSS_SELECTOR, ".bp")
        assert not browser.find_elements(By.CSS_SELECTOR, "button.continue")
