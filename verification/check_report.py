"""Check that the HTML report renders in headless Chromium (Debian's ``chromium``).

Loads the page, takes a screenshot, reads the DOM after its scripts ran, and checks that the
page's own render check (every expected figure and table present) passed, that no script
error was raised and that Chromium logged no console error; with ``--results`` it also checks
that no verification check failed. Exits 0 when all is well, 1 with one line a problem.

Without Chromium (a newcomer's machine) it checks the HTML text for every expected figure and
table instead, says that the rendering was not checked, and passes; under CI (``CI`` set),
where .ci/run installs Chromium, its absence fails.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--enable-logging=stderr", "--v=0"]


def chromium() -> str | None:
    """The Chromium executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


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


def check(page: Path, screenshot: Path, results: Path | None = None) -> list[str]:
    """Problems found (empty when the report renders and every check passed)."""
    if not page.exists():
        return [f"{page} is missing"]
    exe = chromium()
    if exe is None:
        return ["chromium is not installed (apt-get install chromium)"]
    problems = []
    url = page.resolve().as_uri()
    with tempfile.TemporaryDirectory() as profile:
        common = [exe, *FLAGS, f"--user-data-dir={profile}", "--window-size=1280,8000"]
        shot = subprocess.run(common + [f"--screenshot={screenshot}", url], capture_output=True,
                              text=True, timeout=180)
        dom = subprocess.run(common + ["--virtual-time-budget=5000", "--dump-dom", url],
                             capture_output=True, text=True, timeout=180)
    if not screenshot.exists() or screenshot.stat().st_size < 10_000:
        problems.append(f"no screenshot was taken: {shot.stderr.strip()[-300:]}")
    for line in (shot.stderr + dom.stderr).splitlines():
        if "CONSOLE" in line and ("ERROR" in line or "Uncaught" in line):
            problems.append(f"console error: {line.strip()}")
    match = re.search(r'data-render-check="(\w+)"', dom.stdout)
    if not match:
        problems.append("the page's render check did not run (no data-render-check)")
    elif match.group(1) != "ok":
        detail = re.search(r'data-render-problems="([^"]*)"', dom.stdout)
        problems.append(f"render check failed: {detail.group(1) if detail else ''}")
    return problems + _results_problems(results)


def report_problems(tool: str, problems: list[str], success: str) -> int:
    """Print one line a problem (or ``success``), each led by ``tool``; the exit code."""
    for problem in problems or [success]:
        print(f"{tool}: {problem}")
    return 1 if problems else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page", type=Path, nargs="?", default=Path("reports/site/index.html"))
    parser.add_argument("--screenshot", type=Path, default=None)
    parser.add_argument("--results", type=Path, default=None,
                        help="verification/results.json: fail if a check failed")
    args = parser.parse_args(argv)
    screenshot = args.screenshot or args.page.with_name("screenshot.png")
    if chromium() is None and not os.environ.get("CI") and args.page.exists():
        problems = static_check(args.page.read_text()) + _results_problems(args.results)
        print("check_report: chromium is not installed (Debian: apt-get install chromium): "
              "the rendering was not checked, only the HTML text")
    else:
        problems = check(args.page, screenshot, args.results)
    return report_problems("check_report", problems, f"{args.page} renders; every figure and "
                           f"table is there; screenshot {screenshot}")


if __name__ == "__main__":
    sys.exit(main())
