"""The report in a real browser: Debian's headless Chromium, driven by Playwright.

Playwright is pointed at the system browser (``chromium`` on ``PATH``, installed by ``.ci/run``); it downloads
nothing.  The page is opened from a file, as from a USB stick: no console errors, no request but the file
itself, figures laid out with real sizes, no horizontal scrolling at a phone's 390 px, light and dark
schemes, one section a page in print.  Screenshots go to a temporary folder, or to
``$GRASP2F_SCREENSHOT_DIR`` (``GRASP2F_SCREENSHOT_DIR=docs/figures python -m pytest tests/test_report_browser.py``
regenerates the README's pictures).

Without a ``chromium`` on ``PATH`` these tests are skipped with that reason, so the README's test command
passes on any machine; ``.ci/run`` installs the browser and sets ``GRASP2F_REQUIRE_BROWSER=1``, under which a
missing browser fails the tests instead, so CI always runs them.
"""

from __future__ import annotations

import os
import shutil
import struct
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from tests.test_report import FIGURES, HOSTILE_TITLE, SECTIONS, built

CHROMIUM = shutil.which("chromium")
REQUIRED = os.environ.get("GRASP2F_REQUIRE_BROWSER", "") not in ("", "0")
INSTALL = "apt-get install -y chromium fonts-dejavu-core (as .ci/run does)"
pytestmark = pytest.mark.skipif(
    CHROMIUM is None and not REQUIRED,
    reason=f"no chromium on PATH: {INSTALL}; GRASP2F_REQUIRE_BROWSER=1 makes this a failure")
WIDTHS = {"desktop": (1280, 900, 1, False), "phone": (390, 844, 2, True)}


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


@pytest.fixture(scope="module")
def browser():
    assert CHROMIUM is not None, f"GRASP2F_REQUIRE_BROWSER is set and there is no chromium on PATH: {INSTALL}"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


SHOTS = os.environ.get("GRASP2F_SCREENSHOT_DIR")
WHICH = "plain" if SHOTS else "thesis"   # the README's pictures show the example, not the hostile title
TITLE = "Grasp report: whalen1988.toml" if SHOTS else HOSTILE_TITLE


@pytest.fixture(scope="module")
def report_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "report.html"
    path.write_text(built(WHICH)[0], encoding="utf-8")
    return path


def open_page(browser, url, width, height, scale, mobile, scheme="light"):
    ctx = browser.new_context(viewport={"width": width, "height": height}, device_scale_factor=scale,
                              is_mobile=mobile, has_touch=mobile, color_scheme=scheme)
    page = ctx.new_page()
    log = {"console": [], "errors": [], "failed": [], "requests": []}
    page.on("console", lambda m: log["console"].append(f"{m.type}: {m.text}") if m.type in ("error", "warning")
            else None)
    page.on("pageerror", lambda e: log["errors"].append(str(e)))
    page.on("requestfailed", lambda r: log["failed"].append(r.url))
    page.on("request", lambda r: log["requests"].append(r.url))
    page.goto(url, wait_until="load")
    return ctx, page, log


@pytest.mark.parametrize("name", list(WIDTHS))
def test_report_in_chromium(browser, report_file, tmp_path, name):
    width, height, scale, mobile = WIDTHS[name]
    url = report_file.as_uri()
    ctx, page, log = open_page(browser, url, width, height, scale, mobile)
    try:
        assert page.title() == TITLE
        # nothing but the file itself was requested, nothing failed, nothing complained
        assert log["requests"] == [url] and log["failed"] == []
        assert log["console"] == [] and log["errors"] == []
        # every section rendered, in order
        ids = page.eval_on_selector_all("main > section", "els => els.map(e => e.id)")
        assert ids == SECTIONS
        # every figure laid out with a real box, inside the viewport's width
        boxes = page.eval_on_selector_all(
            "figure > svg", "els => els.map(e => { const r = e.getBoundingClientRect(); "
            "return [e.parentElement.id, r.left, r.width, r.height]; })")
        assert {b[0].removeprefix("fig-") for b in boxes} == FIGURES
        for fig, left, w, h in boxes:
            assert w > min(250, width * 0.6) and h > 120, (fig, w, h)
            assert left >= 0 and left + w <= width + 0.5, (fig, left, w)
        # no horizontal scrolling of the page (wide tables scroll inside their own box)
        sw, cw = page.evaluate("[document.documentElement.scrollWidth, document.documentElement.clientWidth]")
        assert sw <= cw, (sw, cw)
        # tables have rows a person can read: the first feasible table's cells have height
        h = page.eval_on_selector("#table-feasible-0 td", "e => e.getBoundingClientRect().height")
        assert h > 10
        shot = Path(SHOTS or tmp_path) / f"report-{name}.png"
        if mobile:   # on the phone, show a table and a figure at 390 px
            page.evaluate("document.getElementById('feasible').scrollIntoView()")
        page.screenshot(path=str(shot))
        assert png_size(shot) == (width * scale, height * scale)
    finally:
        ctx.close()


def test_dark_scheme_and_print_layout(browser, report_file):
    url = report_file.as_uri()

    def luminance(rgb: str) -> float:
        r, g, b = (int(v) for v in rgb[rgb.index("(") + 1:rgb.index(")")].split(",")[:3])
        return (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255

    bg = {}
    for scheme in ("light", "dark"):
        ctx, page, log = open_page(browser, url, 1280, 900, 1, False, scheme)
        try:
            bg[scheme] = (page.evaluate("getComputedStyle(document.body).backgroundColor"),
                          page.evaluate("getComputedStyle(document.body).color"))
            # the figures keep a light panel in both schemes (their ink is dark)
            fig_bg = page.eval_on_selector("#fig-grasp > svg", "e => getComputedStyle(e).backgroundColor")
            assert luminance(fig_bg) > 0.9
            if scheme == "light":
                page.emulate_media(media="print")
                breaks = page.eval_on_selector_all("main > section", "els => els.map(e => getComputedStyle(e)"
                                                   ".breakBefore)")
                assert breaks[2:] == ["page"] * (len(SECTIONS) - 2)
                assert page.eval_on_selector("nav", "e => getComputedStyle(e).display") == "none"
            assert log["console"] == [] and log["errors"] == []
        finally:
            ctx.close()
    assert luminance(bg["light"][0]) > 0.9 and luminance(bg["light"][1]) < 0.3
    assert luminance(bg["dark"][0]) < 0.1 and luminance(bg["dark"][1]) > 0.8
