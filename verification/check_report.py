"""Check that the HTML report renders in headless Chromium (Debian's ``chromium``), and that
the Rerun viewer copied into it draws a recording.

Serves the site folder on loopback (as a published site is served), loads the page through
Playwright for Python, takes a screenshot of the whole page (one viewport at a time, joined,
each part checked to show something of its own; kept at half scale), and checks that the
page's own render check (every expected figure and table present) passed, that no script error
was raised and that the page logged no console error; with ``--results`` it also checks that no
verification check failed. Then it follows the page's link that opens the velocity case in the
embedded viewer and checks its pixels as ``check_viewer.py`` does (screenshot
``viewer-embedded-paper-velocity.png`` beside the page). Exits 0 when all is well, 1 with one
line a problem.

Without Chromium (a newcomer's machine) it checks the HTML text for every expected figure and
table instead, says that the rendering was not checked, and passes; under CI (``CI`` set),
where .ci/run installs Chromium, its absence fails.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import check_viewer  # noqa: E402
from browser import (HEIGHT, WIDTH, browser, chromium, report_problems,  # noqa: E402
                     serve_folder)


def static_check(html: str) -> list[str]:
    """Every expected figure (with its SVG) and table is in the HTML text."""
    problems = []
    figures = re.search(r'name="rotordrop-expected-figures" content="([^"]*)"', html)
    tables = re.search(r'name="rotordrop-expected-tables" content="([^"]*)"', html)
    if not figures or not tables:
        return ["the page does not list its expected figures and tables"]
    for name in figures.group(1).split():
        if not re.search(rf'<figure data-figure="{re.escape(name)}">\s*<svg', html):
            problems.append(f"missing figure {name}")
    for name in tables.group(1).split():
        if f'<table data-table="{name}">' not in html:
            problems.append(f"missing table {name}")
    return problems


def _results_problems(results: Path | None) -> list[str]:
    if results is None:
        return []
    data = json.loads(results.read_text())
    failed = [c["id"] for c in data["checks"] if not c["passed"]]
    return [f"verification checks failed: {', '.join(failed)}"] if failed else []


def check(page: Path, screenshot: Path | None, results: Path | None = None,
          viewer_case="velocity", viewer_timeout: float = 120.0) -> list[str]:
    """Problems found (empty when the report renders, its embedded viewer draws the
    ``viewer_case`` recording, and every check passed; ``viewer_case=None`` skips the viewer,
    ``screenshot=None`` the page's screenshot and the checks of its parts)."""
    if not page.exists():
        return [f"{page} is missing"]
    if chromium() is None:
        return ["chromium is not installed (apt-get install chromium)"]
    problems = []
    errors = []
    with serve_folder(page.parent) as base, browser() as chrome:
        tab = chrome.new_page(viewport={"width": 1280, "height": PART_HEIGHT})
        def console(message):
            # Chromium's own request for /favicon.ico is not the page's
            if message.type == "error" and not message.location.get("url", "").endswith(
                    "/favicon.ico"):
                errors.append(f"console error: {message.text} ({message.location.get('url')})")
        tab.on("console", console)
        tab.on("pageerror", lambda e: errors.append(f"script error: {e}"))
        tab.goto(base + page.name, wait_until="load")
        try:
            tab.wait_for_selector("body[data-render-check]", timeout=30_000)
        except Exception:  # Playwright's TimeoutError
            problems.append("the page's render check did not run (no data-render-check)")
        if screenshot is not None:
            problems += paged_screenshot(tab, screenshot)
        state = tab.get_attribute("body", "data-render-check")
        if state is not None and state != "ok":
            problems.append("render check failed: "
                            + (tab.get_attribute("body", "data-render-problems") or ""))
        problems += errors
        if viewer_case is not None:
            link = tab.query_selector(f'a.viewer-link[data-case="{viewer_case}"]')
            if link is None:
                problems.append(f"no link opens the {viewer_case} case in the embedded viewer")
            else:
                href = link.get_attribute("href") or ""
                if "url=" not in href:
                    problems.append(f"the viewer link was not made: {href!r}")
                else:
                    viewer = chrome.new_page(viewport={"width": WIDTH, "height": HEIGHT})
                    shot = page.with_name(f"viewer-embedded-paper-{viewer_case}.png")
                    pixels = check_viewer.watch(viewer, base + href, shot, viewer_timeout)
                    problems += [f"embedded viewer: {p}"
                                 for p in check_viewer.problems_of(pixels)]
    return problems + site_problems(page.parent) + _results_problems(results)


PART_HEIGHT = 2000   # px: one viewport; Chromium's full-page capture repeats past about 8200
# px: a last part this short may be one colour: the page's bottom margin and nothing else (a
# page 42018 px tall, 21 parts and 18 px, in the rehearsal of b3afcc4)
MARGIN_HEIGHT = 64


def paged_screenshot(tab, screenshot: Path) -> list[str]:
    """The whole page as one PNG, captured one viewport at a time and joined (a full-page
    capture of a page this long repeats its top from about 8200 px down); problems found.

    Each part must show something (more than one colour; but a last part of no more than
    MARGIN_HEIGHT px, the page's bottom margin) and differ from every other part, and the parts
    must reach the page's end: a part that repeats another is the capture's fault."""
    import matplotlib.image as mpimg
    import numpy as np
    height = int(tab.evaluate("document.documentElement.scrollHeight"))
    parts, problems = [], []
    for top in range(0, height, PART_HEIGHT):
        tab.evaluate(f"window.scrollTo(0, {top})")
        tab.wait_for_timeout(50)
        # the last part ends at the page's end: the browser scrolls no further than that
        shown = int(tab.evaluate("window.scrollY"))
        png = tab.screenshot(full_page=False)
        image = mpimg.imread(io.BytesIO(png), format="png")[:, :, :3]
        parts.append(image[top - shown:])
    tab.evaluate("window.scrollTo(0, 0)")
    for i, part in enumerate(parts):
        margin = i == len(parts) - 1 and 0 < part.shape[0] <= MARGIN_HEIGHT
        if part.size == 0 or (np.ptp(part) == 0 and not margin):
            problems.append(f"screenshot part {i + 1} of {len(parts)} is blank")
        for j in range(i):
            if parts[j].shape == part.shape and np.array_equal(parts[j], part):
                problems.append(f"screenshot parts {j + 1} and {i + 1} are the same image")
    whole = np.concatenate(parts, axis=0)
    if whole.shape[0] != height:
        problems.append(f"the screenshot is {whole.shape[0]} px tall, the page {height} px")
    # kept at half the scale, each pixel the mean of four: the whole page at full scale (8.9
    # MB) alone would take the published site past its 150 MB
    rows, cols = whole.shape[0] // 2 * 2, whole.shape[1] // 2 * 2
    half = whole[:rows, :cols].reshape(rows // 2, 2, cols // 2, 2, 3).mean(axis=(1, 3))
    mpimg.imsave(screenshot, half)
    if not screenshot.exists() or screenshot.stat().st_size < 10_000:
        problems.append("no screenshot was taken")
    return problems


SITE_LIMIT_BYTES = 150e6


def site_problems(site: Path) -> list[str]:
    """The published site must stay under 150 MB, its viewer included."""
    size = sum(p.stat().st_size for p in site.rglob("*") if p.is_file())
    return [] if size < SITE_LIMIT_BYTES else [
        f"the site {site} is {size / 1e6:.1f} MB: keep it under {SITE_LIMIT_BYTES / 1e6:g} MB"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page", type=Path, nargs="?", default=Path("reports/site/index.html"))
    parser.add_argument("--screenshot", type=Path, default=None)
    parser.add_argument("--results", type=Path, default=None,
                        help="verification/results.json: fail if a check failed")
    args = parser.parse_args(argv)
    screenshot = args.screenshot or args.page.with_name("screenshot.png")
    if chromium() is None and not os.environ.get("CI") and args.page.exists():
        problems = (static_check(args.page.read_text()) + site_problems(args.page.parent)
                    + _results_problems(args.results))
        print("check_report: chromium is not installed (Debian: apt-get install chromium): "
              "the rendering was not checked, only the HTML text")
    else:
        problems = check(args.page, screenshot, args.results)
    return report_problems("check_report", problems, f"{args.page} renders; every figure and "
                           f"table is there; the embedded viewer draws the velocity case; "
                           f"screenshots {screenshot}, "
                           f"{args.page.with_name('viewer-embedded-paper-velocity.png')}")


if __name__ == "__main__":
    sys.exit(main())
