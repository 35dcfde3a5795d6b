"""`clog report` output opened in a real browser: headless Chromium from the distribution's
package (/usr/bin/chromium), driven by Playwright (`make test-browser` installs both). Every
figure loads, no request leaves the file, nothing overflows horizontally at 1280 px, and the page
title and banners name the campaign, its tier and its scene.

Marked ``browser`` (not in `make test`); skipped with the reason where Chromium or Playwright is
absent."""
from __future__ import annotations

import shutil

import pytest

from campaign_helpers import run_clog, write_campaign

pytestmark = pytest.mark.browser

#: the flags this machine's closed network needs (no background connections), and no sandbox as root
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]

REDUCED_SYN = """\
name: browser-check
seed: 3
trials: 6
model: synthetic-logistic
synthetic: {phi50: 0.15, width: 0.03}
scene:
  h_d: 6
  l_d: 12
  stop_D: 50
grid:
  phi: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
  w_d: [1.8, 2.4]
"""


def _chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip("Chromium is not installed (Debian package chromium; `make test-browser` "
                    "installs it)")
    return path


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("browser")
    camp = write_campaign(d, text=REDUCED_SYN)
    run_clog("run", str(camp), "--store", str(d / "store"), "--no-progress", cwd=d, check=True,
             timeout=600)
    run_clog("analyze", str(d / "store"), "--n-boot", "50", cwd=d, check=True, timeout=600)
    run_clog("report", str(d / "store"), cwd=d, check=True, timeout=600)
    return d / "store" / "report" / "index.html"


@pytest.fixture(scope="module")
def page(report):
    chromium = _chromium()
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="Playwright for Python is not installed (pip install "
                                          "'.[browser]'; `make test-browser` installs it)")
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS, headless=True)
        context = browser.new_context(viewport={"width": 1280, "height": 900})
        pg = context.new_page()
        requests: list[str] = []
        pg.on("request", lambda r: requests.append(r.url))
        failed: list[str] = []
        pg.on("requestfailed", lambda r: failed.append(r.url))
        pg.goto(report.as_uri(), wait_until="load")
        pg.wait_for_load_state("networkidle")
        yield pg, report, requests, failed
        browser.close()


def test_every_figure_loads(page):
    pg, _, _, failed = page
    imgs = pg.eval_on_selector_all(
        "img", "els => els.map(e => ({alt: e.alt, ok: e.complete && e.naturalWidth > 0, "
               "w: e.naturalWidth, h: e.naturalHeight}))")
    assert len(imgs) >= 5, imgs
    bad = [i["alt"] for i in imgs if not i["ok"]]
    assert not bad, f"figures that did not load: {bad}"
    assert all(i["w"] >= 200 and i["h"] >= 150 for i in imgs), imgs
    assert not failed


def test_no_request_leaves_the_file(page):
    pg, report, requests, _ = page
    leaving = [u for u in requests if u != report.as_uri() and not u.startswith(("data:", "blob:"))]
    assert not leaving, leaving
    # nothing the page refers to is fetched from anywhere else either (stylesheets, fonts, frames)
    refs = pg.evaluate("""() => performance.getEntriesByType('resource').map(e => e.name)""")
    assert all(r.startswith("data:") for r in refs), refs


def test_no_horizontal_overflow_at_1280px(page):
    pg, _, _, _ = page
    width = pg.evaluate("() => [document.documentElement.scrollWidth, window.innerWidth]")
    assert width[0] <= width[1], f"page is {width[0]} px wide in a {width[1]} px window"
    # and no element sticks out of the page to the right (a table, a figure, a pre block)
    # (inside a box that scrolls or clips horizontally is fine: the page itself does not widen)
    wide = pg.evaluate("""() => {
        const boxed = e => { for (let a = e.parentElement; a && a !== document.body; a = a.parentElement) {
            if (['auto', 'scroll', 'hidden'].includes(getComputedStyle(a).overflowX)) return true; }
            return false; };
        return [...document.body.querySelectorAll('*')]
            .filter(e => e.getBoundingClientRect().right > window.innerWidth + 0.5 && !boxed(e))
            .map(e => e.tagName + ' ' + Math.round(e.getBoundingClientRect().right)); }""")
    assert not wide, wide[:10]


def test_title_and_banners_name_the_campaign_tier_and_scene(page):
    pg, _, _, _ = page
    title = pg.title()
    assert "browser-check" in title, title
    banners = pg.eval_on_selector_all(".banner, .fid", "els => els.map(e => e.innerText)")
    text = " ".join(banners).lower()
    assert "synthetic" in text, banners                       # the tier (no solver: a model)
    assert "reduced scene" in text and "stop_d" in text, banners
    assert "browser-check" in pg.inner_text("h1")
