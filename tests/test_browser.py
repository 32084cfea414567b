"""The panels in a real browser: JupyterLab 4 served on 127.0.0.1, driven by Playwright in
Debian's Chromium (issue 6; ../shared/BROWSER-TESTS.md has the recipe).

Each test opens a fresh copy of a notebook, runs all its cells, moves a control the way a
student would (keyboard on the slider, or a value typed into its readout) and checks that the
panel's message and figure change to what the library says they should be. Screenshots of the
panels go to ``tests/browser_shots/`` (``docs/img/`` holds the README's copies).

Under ``CI=true`` a missing Chromium or Playwright is a failure; elsewhere the tests skip.
"""

from __future__ import annotations

import contextlib
import html
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from chromium import CHROMIUM, need_browser

from discrete_actions import report, simulation, widgets
from discrete_actions.experiences import load_shipped
from discrete_actions.naming import name_command
from discrete_actions.pipeline import Config, Pipeline

ROOT = Path(__file__).resolve().parents[1]
SHOTS = Path(__file__).resolve().parent / "browser_shots"
ARGS = [
    "--disable-gpu", "--disable-dev-shm-usage", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
]  # fmt: skip


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on a temporary copy of the notebooks, with its own config."""
    need_browser("browser tests")
    base = tmp_path_factory.mktemp("lab")
    work = base / "notebooks"
    work.mkdir()
    for name in ("01_the_robot.ipynb", "02_collecting_experiences.ipynb", "03_dynamic_time_warping.ipynb",
                 "04_the_alphabet.ipynb", "05_distinctive_outcomes.ipynb", "06_distinctive_experiences.ipynb",
                 "07_discrete_actions.ipynb", "08_ground_truth_and_null_data.ipynb",
                 "09_planning_with_actions.ipynb", "10_what_the_method_can_and_cannot_tell.ipynb",
                 "11_preconditions_and_symbols.ipynb"):  # fmt: skip
        shutil.copy(ROOT / "notebooks" / name, work / name)
    config = base / "config"
    (config / "labconfig").mkdir(parents=True)
    (config / "labconfig" / "page_config.json").write_text(
        json.dumps({"disabledExtensions": {"@jupyterlab/apputils-extension:announcements": True}})
    )
    tracker = base / "settings" / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True)
    (tracker / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "defer"}))
    env = os.environ | {
        "JUPYTER_CONFIG_DIR": str(config),
        "JUPYTER_RUNTIME_DIR": str(base / "runtime"),
        "JUPYTERLAB_SETTINGS_DIR": str(base / "settings"),
        "JUPYTERLAB_WORKSPACES_DIR": str(base / "workspaces"),
    }
    port = _free_port()
    cmd = [
        sys.executable, "-m", "jupyter", "lab", "--allow-root", "--no-browser", "--ServerApp.ip=127.0.0.1",
        f"--port={port}", "--IdentityProvider.token=", "--LabApp.news_url=None",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        "--LabApp.extension_manager=readonly", "--LabApp.expose_app_in_browser=True", f"--notebook-dir={work}",
    ]  # fmt: skip
    log = open(base / "lab.log", "w")
    server = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.time() + 60
        while time.time() < deadline:
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=1):
                break
            time.sleep(0.3)
        else:
            pytest.fail(f"JupyterLab did not start: {(base / 'lab.log').read_text()[-2000:]}")
        yield f"http://127.0.0.1:{port}", base
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=30)
        log.close()


@pytest.fixture(scope="module")
def browser(lab):
    from playwright.sync_api import sync_playwright

    _, base = lab
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(base / "chromium"), executable_path=str(CHROMIUM), headless=True, args=ARGS,
            viewport={"width": 1400, "height": 1000},
        )  # fmt: skip
        ctx.set_default_timeout(120_000)
        yield ctx
        ctx.close()


def open_and_run(browser, url: str, name: str):
    """Open notebook ``name``, wait for its kernel, run every cell, wait until they are done."""
    SHOTS.mkdir(exist_ok=True)
    page = browser.new_page()
    page.goto(f"{url}/lab/tree/{name}?reset")
    page.wait_for_selector(".jp-Notebook .jp-Cell")
    status = """() => {
        const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
        const k = w && w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel;
        return k ? k.status : 'none';
    }"""
    done = """() => {
        const w = window.jupyterapp.shell.currentWidget;
        return w.content.widgets.every(c => c.model.type !== 'code' || c.model.executionCount !== null);
    }"""
    page.wait_for_function(f"({status})() === 'idle'")
    page.evaluate("window.jupyterapp.commands.execute('notebook:run-all-cells')")
    try:
        page.wait_for_function(f"({done})() && ({status})() === 'idle'", timeout=600_000, polling=500)
    except Exception:
        page.screenshot(path=str(SHOTS / f"failed_{name}.png"))
        raise
    errors = page.locator(".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']")
    tracebacks = [t for t in errors.all_inner_texts() if "Traceback" in t or "Error" in t]
    assert not tracebacks, tracebacks[:1]
    return page


def panel_of(page, label: str):
    """The panel (the outermost widget box) whose controls include ``label``."""
    box = page.locator(".jp-OutputArea-output .widget-vbox", has=page.get_by_text(label, exact=False)).first
    box.scroll_into_view_if_needed()
    box.wait_for()
    return box


def message(panel) -> str:
    return panel.locator(".widget-html-content").last.inner_text().strip()


def image(panel) -> str:
    return panel.locator(".widget-output img").last.get_attribute("src") or ""


def wait_for_message(page, panel, expected: str, timeout: float = 60.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if message(panel) == expected:
            return
        page.wait_for_timeout(250)
    assert message(panel) == expected


def slider(panel, description: str):
    """The slider of ``panel`` whose label is exactly ``description``."""
    label = panel.page.locator("label.widget-label", has_text=re.compile(f"^{re.escape(description)}$"))
    return panel.locator(".widget-slider", has=label).first


def type_into_readout(panel, description: str, value: str) -> None:
    """Type ``value`` into the readout of the slider labelled ``description``, then Enter."""
    readout = slider(panel, description).locator(".widget-readout")
    readout.click()
    readout.press("Control+a")
    readout.type(value)
    readout.press("Enter")


def test_figure2_panel_follows_alpha_and_grid(lab, browser):
    url, _ = lab
    SHOTS.mkdir(exist_ok=True)
    pipe = Pipeline(load_shipped())
    expect = {cfg: report.actions_line(pipe.run(cfg)) for cfg in
              (Config(), Config(alpha=0.02), Config(alpha=0.02, grid=8))}  # fmt: skip
    assert len(set(expect.values())) == 3, "the library must give three different answers"
    page = open_and_run(browser, url, "07_discrete_actions.ipynb")
    panel = panel_of(page, "grid G")
    wait_for_message(page, panel, expect[Config()])
    first = image(panel)
    assert first.startswith("data:image/png")
    panel.screenshot(path=str(SHOTS / "figure2_panel.png"))

    # alpha: a selection slider; its handle moves one option per arrow key (0.01 -> 0.02)
    handle = slider(panel, "alpha").locator(".noUi-handle")
    handle.focus()
    handle.press("ArrowRight")
    wait_for_message(page, panel, expect[Config(alpha=0.02)])
    second = image(panel)
    assert second != first

    type_into_readout(panel, "grid G (G x G cells)", "8")
    wait_for_message(page, panel, expect[Config(alpha=0.02, grid=8)])
    assert image(panel) not in (first, second)
    panel.screenshot(path=str(SHOTS / "figure2_panel_grid8.png"))
    page.close()


def test_robot_panel_follows_the_wheel_speeds(lab, browser):
    url, _ = lab

    def expected(r: float, l: float) -> str:  # noqa: E741
        samples = simulation.wheels_run(r, l).samples
        return (f"measured over the run: translational {samples[:, 3].mean():.0f} mm/s, "
                f"rotational {samples[:, 4].mean():.1f} deg/s")  # fmt: skip

    page = open_and_run(browser, url, "01_the_robot.ipynb")
    panel = panel_of(page, "right wheel r")
    wait_for_message(page, panel, expected(150.0, 50.0))
    first = image(panel)
    type_into_readout(panel, "right wheel r (mm/s)", "-100")
    wait_for_message(page, panel, expected(-100.0, 50.0))
    second = image(panel)
    assert second != first
    type_into_readout(panel, "left wheel l (mm/s)", "100")
    wait_for_message(page, panel, expected(-100.0, 100.0))
    assert image(panel) not in (first, second)
    panel.screenshot(path=str(SHOTS / "robot_panel.png"))
    page.close()


def test_dtw_panel_follows_the_band(lab, browser):
    url, _ = lab
    es = load_shipped()
    forward, backward = (  # as notebook 03 chooses them: the first wheels runs with these names
        next(int(i) for i in es.indices("wheels") if name_command(*es.params[i]) == name)
        for name in ("forward", "backward")
    )
    local = widgets.dtw_panel(es, experience=forward, other=backward)  # the same panel, in this process

    def expected(**values) -> str:
        local.set_values(**values)
        return re.sub("<[^>]+>", "", local.message.value)

    full, band5 = expected(band=None), expected(band=5)
    assert full != band5
    page = open_and_run(browser, url, "03_dynamic_time_warping.ipynb")
    panel = panel_of(page, "DTW band")
    wait_for_message(page, panel, full)
    first = image(panel)
    panel.locator("select").select_option(label="5")
    wait_for_message(page, panel, band5)
    assert image(panel) != first
    panel.screenshot(path=str(SHOTS / "dtw_panel.png"))
    page.close()


def test_alphabet_panel_reclusters_and_keeps_its_centroid_picture(lab, browser):
    """The alphabet panel draws its centroids into an Output nested in the panel: a new k must
    redraw it, a new experience must not (only the token strip changes)."""
    url, _ = lab
    pipe = Pipeline(load_shipped())

    def expected(k: int) -> str:
        return f"L = 50, k = {k}, full DTW: inertia {pipe.run(Config(k=k)).alphabet.inertia:.1f}"

    page = open_and_run(browser, url, "04_the_alphabet.ipynb")
    panel = panel_of(page, "k (centroids)")
    wait_for_message(page, panel, expected(8))
    images = panel.locator(".widget-output img")

    def pictures() -> tuple[str, str]:  # (the centroids, the token strip)
        return images.first.get_attribute("src") or "", images.last.get_attribute("src") or ""

    assert images.count() == 2
    centroids, strip = pictures()
    type_into_readout(panel, "k (centroids)", "6")
    wait_for_message(page, panel, expected(6))
    centroids6, strip6 = pictures()
    assert centroids6 != centroids and strip6 != strip
    type_into_readout(panel, "experience", "11")
    deadline = time.time() + 60
    while pictures()[1] == strip6 and time.time() < deadline:
        page.wait_for_timeout(250)
    assert pictures()[1] != strip6 and pictures()[0] == centroids6
    assert images.count() == 2  # redrawn in place, not appended
    panel.screenshot(path=str(SHOTS / "alphabet_panel.png"))
    page.close()


def test_study_panel_follows_factor_and_measure(lab, browser):
    from discrete_actions import study, study_panel

    url, _ = lab
    rows = study.read(study_panel.committed_results())
    expect = {(f, m): study_panel.summary(rows, f, m) for f, m in (("k", "actions"), ("L", "actions"), ("L", "recall"))}
    assert len(set(expect.values())) == 3, "the committed results must give three different answers"
    page = open_and_run(browser, url, "10_what_the_method_can_and_cannot_tell.ipynb")
    panel = panel_of(page, "measure")
    wait_for_message(page, panel, expect[("k", "actions")])
    first = image(panel)
    assert first.startswith("data:image/png")
    panel.locator("select").first.select_option(label="L")
    wait_for_message(page, panel, expect[("L", "actions")])
    second = image(panel)
    assert second != first
    panel.locator("select").nth(1).select_option(label="recall")
    wait_for_message(page, panel, expect[("L", "recall")])
    assert image(panel) not in (first, second)
    page.close()


def test_a_live_panel_is_its_widget_and_not_also_its_picture(lab, browser):
    """A panel's output holds the widget view and a PNG of it (for static views, issue 19):
    JupyterLab renders the widget, once, and not the PNG beside it."""
    url, _ = lab
    page = open_and_run(browser, url, "10_what_the_method_can_and_cannot_tell.ipynb")
    panel = panel_of(page, "measure")
    panel.locator(".widget-output img").last.wait_for()
    outputs = panel.evaluate(
        """el => Array.from(el.closest('.jp-Cell').querySelectorAll('.jp-Cell-outputArea > .jp-OutputArea-child'))
            .map(c => c.querySelector(':scope > .jp-OutputArea-output'))
            .map(o => ({widget: !!o.querySelector('.widget-vbox'), image: o.matches('.jp-RenderedImage'),
                        pictures: o.querySelectorAll('img').length,
                        drawn: o.querySelectorAll('.widget-output img').length}))"""
    )
    # one output, the widget; the one picture in it is the one the panel's output area draws
    assert outputs == [{"widget": True, "image": False, "pictures": 1, "drawn": 1}]
    page.close()


# -- one control per remaining panel (issue #18, "Every control acts") -------------------------
def _text(panel) -> str:
    """A panel's message as the browser shows it (the library's HTML without its tags)."""
    return html.unescape(re.sub("<[^>]+>", "", panel.message.value))


def _wait_for_change(page, panel, old_message: str, old_image: str, timeout: float = 120.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if message(panel) != old_message and image(panel) not in (old_image, ""):
            return
        page.wait_for_timeout(250)
    assert message(panel) != old_message and image(panel) != old_image


def test_experience_panel_follows_its_slider(lab, browser):
    url, _ = lab
    es = load_shipped()
    expected = {i: f"experience {i} of {es.n}: {es.controller[i]}, {es.durations[i]:.1f} s" for i in (0, 1)}
    page = open_and_run(browser, url, "02_collecting_experiences.ipynb")
    panel = panel_of(page, "experience")
    wait_for_message(page, panel, expected[0])
    first = image(panel)
    handle = slider(panel, "experience").locator(".noUi-handle")
    handle.focus()
    handle.press("ArrowRight")
    wait_for_message(page, panel, expected[1])
    assert image(panel) != first
    page.close()


def test_outcomes_panel_follows_alpha(lab, browser, tmp_path):
    url, _ = lab
    local = widgets.outcomes_panel(Pipeline(load_shipped()), settings_path=tmp_path / "none.json")
    first_text = _text(local)
    local.set_values(alpha=0.02)
    second_text = _text(local)
    assert first_text != second_text
    page = open_and_run(browser, url, "05_distinctive_outcomes.ipynb")
    panel = panel_of(page, "test")
    wait_for_message(page, panel, first_text)
    first = image(panel)
    handle = slider(panel, "alpha").locator(".noUi-handle")
    handle.focus()
    handle.press("ArrowRight")  # 0.01 -> 0.02
    wait_for_message(page, panel, second_text)
    assert image(panel) != first
    page.close()


def test_figure1_panel_follows_the_level_and_the_centroid(lab, browser, tmp_path):
    """Notebook 06: the experience-selection level changes the runs counted per centroid; the
    centroid menu greys every run that centroid does not select."""
    url, _ = lab
    local = widgets.figure1_panel(Pipeline(load_shipped()), settings_path=tmp_path / "none.json")
    texts = [_text(local)]
    local.set_values(experience_alpha=0.1)
    texts.append(_text(local))
    local.set_values(centroid=5)
    texts.append(_text(local))
    assert len(set(texts)) == 3
    page = open_and_run(browser, url, "06_distinctive_experiences.ipynb")
    panel = panel_of(page, "experience alpha")
    wait_for_message(page, panel, texts[0])
    first = image(panel)
    handle = slider(panel, "experience alpha").locator(".noUi-handle")
    handle.focus()
    handle.press("ArrowRight")  # 0.05 -> 0.1
    wait_for_message(page, panel, texts[1])
    second = image(panel)
    assert second != first
    panel.locator("select").select_option(label="C5")
    wait_for_message(page, panel, texts[2])
    assert image(panel) not in (first, second)
    panel.screenshot(path=str(SHOTS / "figure1_panel.png"))
    page.close()


def test_null_panel_follows_alpha(lab, browser):
    url, _ = lab
    page = open_and_run(browser, url, "08_ground_truth_and_null_data.ipynb")
    panel = panel_of(page, "alpha")
    deadline = time.time() + 120
    while "alpha = 0.01:" not in message(panel) and time.time() < deadline:
        page.wait_for_timeout(250)
    old_message, old_image = message(panel), image(panel)
    assert "alpha = 0.01:" in old_message
    handle = slider(panel, "alpha").locator(".noUi-handle")
    handle.focus()
    handle.press("ArrowRight")  # 0.01 -> 0.02: the 20 null data sets are tested again
    _wait_for_change(page, panel, old_message, old_image, timeout=300)
    assert "alpha = 0.02:" in message(panel)
    page.close()


def test_plan_panel_follows_the_action_set(lab, browser):
    url, _ = lab
    page = open_and_run(browser, url, "09_planning_with_actions.ipynb")
    panel = panel_of(page, "goal x")
    deadline = time.time() + 120
    while not message(panel).startswith("learned actions:") and time.time() < deadline:
        page.wait_for_timeout(250)
    old_message, old_image = message(panel), image(panel)
    assert old_message.startswith("learned actions:")
    panel.locator("button", has_text=re.compile("^handcoded$")).click()
    _wait_for_change(page, panel, old_message, old_image)
    assert message(panel).startswith("handcoded actions:")
    page.close()


def _operators(text: str) -> int:
    """The ground operators a pddl panel's message reports (``... (2656 operators; ...``)."""
    found = re.search(r"\((\d+) operators;", text)
    assert found, text
    return int(found.group(1))


def test_pddl_panel_follows_the_preconditions(lab, browser):
    """Notebook 11: dropping the learned preconditions replans on the lattice without them, so
    pyperplan grounds at least as many operators and the panel redraws its plan."""
    url, _ = lab
    page = open_and_run(browser, url, "11_preconditions_and_symbols.ipynb")
    panel = panel_of(page, "preconditions")
    deadline = time.time() + 120
    while not message(panel).startswith("pyperplan:") and time.time() < deadline:
        page.wait_for_timeout(250)
    old_message, old_image = message(panel), image(panel)
    assert old_message.startswith("pyperplan:"), old_message
    panel.locator("button", has_text=re.compile("^without$")).click()
    _wait_for_change(page, panel, old_message, old_image)
    assert message(panel).startswith("pyperplan:")
    assert _operators(message(panel)) >= _operators(old_message)
    panel.screenshot(path=str(SHOTS / "pddl_panel.png"))
    page.close()
