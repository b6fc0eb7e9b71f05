"""Check that the built documentation renders in headless Chromium (Debian's ``chromium``,
driven by Playwright for Python, as ``check_report.py`` does for the report).

Serves the site folder on loopback and opens the docs' index, the user guide's first pages and
the API reference of ``simulate``: each must load with no script or console error and show its
own heading (and the API page the signature of ``simulate``); the search index must exist and
name the guide's pages; the command-line reference must have every subcommand of the parser.
Screenshots ``docs-index.png``, ``docs-guide.png`` (the guide's first page),
``docs-first-drop.png`` and ``docs-api-simulate.png`` are written beside the docs' folder. Then
the whole published site (the report with the docs under it) must stay under the report's size
limit. Exits 0 when all
is well, 1 with one line a problem.

Without Chromium (a newcomer's machine) it checks the files and the search index, says that the
rendering was not checked, and passes; under CI (``CI`` set) its absence fails.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from browser import browser, chromium, report_problems, serve_folder  # noqa: E402
from check_report import site_problems  # noqa: E402

# page (relative to the docs' root) -> the heading it must show, and its screenshot
PAGES = {
    "index.html": ("rotordrop", "docs-index.png"),
    "cli.html": ("Command-line reference", None),
    "guide/index.html": ("User guide", None),
    "guide/install.html": ("Install", "docs-guide.png"),
    "guide/first-drop.html": ("A first drop", "docs-first-drop.png"),
    "generated/rotordrop.simulate.html": ("rotordrop.simulate", "docs-api-simulate.png"),
}


def file_problems(docs: Path) -> list[str]:
    """Every page and the search index are there, and the index names the guide's pages."""
    problems = [f"{docs / page} is missing" for page in PAGES if not (docs / page).exists()]
    cli = docs / "cli.html"
    if cli.exists():
        # the command-line reference is generated from the parser: every subcommand is there
        from rotordrop.cli import build_parser
        text = cli.read_text()
        commands = [name for action in build_parser()._actions
                    if hasattr(action, "choices") and isinstance(action.choices, dict)
                    for name in action.choices]
        problems += [f"{cli} lacks the subcommand rotordrop {name}" for name in commands
                     if f"rotordrop {name}" not in text]
    index = docs / "searchindex.js"
    if not index.exists():
        problems.append(f"{index} is missing: the site has no search")
    elif "first-drop" not in index.read_text() or "simulate" not in index.read_text():
        problems.append(f"{index} does not index the guide and the API")
    return problems


def _console(message, errors: list) -> None:
    # Chromium's own request for /favicon.ico is not the page's
    url = message.location.get("url", "")
    if message.type == "error" and not url.endswith("/favicon.ico"):
        errors.append(f"console error: {message.text} ({url})")


def render_problems(docs: Path, shots: Path) -> list[str]:
    """Open each page in Chromium: its heading, no script or console error, a screenshot."""
    problems = []
    with serve_folder(docs) as base, browser() as chrome:
        for page, (heading, shot) in PAGES.items():
            tab = chrome.new_page(viewport={"width": 1280, "height": 1400})
            errors = []
            tab.on("pageerror", lambda e, errors=errors: errors.append(f"script error: {e}"))
            tab.on("console", lambda m, errors=errors: _console(m, errors))
            tab.goto(base + page, wait_until="load")
            shown = tab.inner_text("article h1") if tab.query_selector("article h1") else ""
            if heading not in shown:
                problems.append(f"{page}: its heading is {shown!r}, not {heading!r}")
            if page.endswith("rotordrop.simulate.html"):
                signature = tab.query_selector("dl.py.function dt")
                if signature is None or "simulate" not in signature.inner_text():
                    problems.append(f"{page}: no signature of simulate")
            problems += [f"{page}: {e}" for e in errors]
            if shot:
                tab.screenshot(path=str(shots / shot), full_page=False)
            tab.close()
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("docs", type=Path, nargs="?", default=Path("reports/site/docs"))
    args = parser.parse_args(argv)
    docs = args.docs
    problems = file_problems(docs)
    if not problems:
        if chromium() is None and not os.environ.get("CI"):
            print("check_docs: chromium is not installed (Debian: apt-get install chromium): "
                  "the rendering was not checked, only the files")
        else:
            problems += render_problems(docs, docs.parent)
    problems += site_problems(docs.parent)   # the report's limit, the docs included
    return report_problems("check_docs", problems, f"{docs} renders: the index, the guide and "
                           f"the API of simulate, with search; screenshots in {docs.parent}")


if __name__ == "__main__":
    sys.exit(main())
