"""The HTML report: built from quick runs, opened in headless Chromium, every figure and table
present, no console error. Skipped with a reason where Chromium is absent, except under CI
(.ci/run installs it), where its absence fails."""

import os
import sys
from pathlib import Path

import pytest

from rotordrop.reporting.page import build_report
from rotordrop.checks.verification import run_checks

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import check_report  # noqa: E402


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    results = out / "results.json"
    from rotordrop.io import write_json_atomic
    write_json_atomic(results, run_checks(rrd_dir=None, quick=True, log=lambda *_: None))
    return build_report(out=out, verification=results, quick=True, workers=1,
                        log=lambda *_: None), results


def test_report_is_self_contained(report):
    page, _ = report
    html = page.read_text()
    assert html.count("<svg") >= 22
    # nothing is fetched: no external source, stylesheet or link (namespace URIs are not loads)
    for forbidden in ('src="http', "src='http", 'href="http', "<link", "url(http", "@import"):
        assert forbidden not in html
    for rrd in ("runs/paper-none.rrd", "runs/paper-velocity.rrd", "runs/paper-whirl.rrd"):
        assert rrd in html and (page.parent / rrd).exists()
    assert (page.parent / "runs" / "rotordrop.rbl").exists()


def test_embedded_viewer_check_fails_without_the_viewer(report, tmp_path):
    """A site whose copied viewer lost its .wasm: the page renders, the viewer draws nothing."""
    if check_report.chromium() is None:
        pytest.skip("chromium is not installed (apt-get install chromium)")
    import shutil
    page, _ = report
    site = tmp_path / "site"
    shutil.copytree(page.parent, site, ignore=shutil.ignore_patterns("re_viewer_bg.wasm"))
    # the page's screenshot (half a minute on two busy cores) is not what this test is about
    problems = check_report.check(site / page.name, None, viewer_timeout=15)
    assert any(p.startswith("embedded viewer:") for p in problems), problems


def test_the_site_carries_the_viewer_and_stays_small(report):
    page, _ = report
    site = page.parent
    from rotordrop.reporting.webviewer import FILES
    for name in FILES:
        assert (site / "viewer" / name).stat().st_size > 0
    index = (site / "viewer" / "index.html").read_text()
    assert "fonts.googleapis" not in index and "re_viewer_bg.wasm" in index
    size = sum(p.stat().st_size for p in site.rglob("*") if p.is_file())
    assert size < 150e6
    assert not list(site.rglob("cases"))  # the studies' caches stay in the work folder
    assert "viewer/index.html" in page.read_text()


# That the whole report renders in Chromium with every figure and table and its embedded viewer
# drawing is what nox -s verify's check_report.py shows on the real report; the tests here show
# that the check can fail.
def test_render_check_catches_a_missing_figure(report, tmp_path):
    if check_report.chromium() is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing under CI: .ci/run installs it")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    page, _ = report
    broken = tmp_path / "broken.html"
    html = page.read_text()
    start = html.index('<figure data-figure="sweep">')
    end = html.index("</figure>", start) + len("</figure>")
    broken.write_text(html[:start] + html[end:])
    problems = check_report.check(broken, None, viewer_case=None)
    assert any("missing figure sweep" in p for p in problems)


def test_static_check_without_a_browser(report):
    """The fallback for machines without Chromium still finds a missing figure or table."""
    page, _ = report
    html = page.read_text()
    assert check_report.static_check(html) == []
    start = html.index('<figure data-figure="regime">')
    broken = html[:start] + html[html.index("</figure>", start) + len("</figure>"):]
    broken = broken.replace('<table data-table="checks">', '<table>')
    problems = check_report.static_check(broken)
    assert "missing figure regime" in problems and "missing table checks" in problems


def test_python_api_has_the_command_names():
    import rotordrop
    for name in ("simulate", "sweep", "report"):
        assert callable(getattr(rotordrop, name))


def test_paged_screenshot_shows_the_whole_long_page(tmp_path):
    """A 15000 px page of bands of known colours: the joined screenshot, kept at half scale, is
    half as tall as the page and shows each band's own colour where the band is (a full-page
    capture repeats its top from about 8200 px down), and a page whose parts repeat is
    caught."""
    if check_report.chromium() is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing under CI: .ci/run installs it")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    import matplotlib.image as mpimg
    from browser import browser, serve_folder
    colours = [(i * 16 % 256, (255 - i * 16) % 256, i * 40 % 256) for i in range(15)]
    bands = "".join(f'<div style="height:1000px;background:rgb{c}"></div>' for c in colours)
    (tmp_path / "long.html").write_text(
        f'<html><body style="margin:0">{bands}</body></html>')
    with serve_folder(tmp_path) as base, browser() as chrome:
        tab = chrome.new_page(viewport={"width": 400, "height": check_report.PART_HEIGHT})
        tab.goto(base + "long.html")
        problems = check_report.paged_screenshot(tab, tmp_path / "shot.png")
        image = mpimg.imread(tmp_path / "shot.png")[:, :, :3]
        assert problems == []
        assert image.shape[:2] == (7500, 200)
        for i, colour in enumerate(colours):
            shown = (image[i * 500 + 250, 100] * 255).round()
            assert tuple(shown) == colour, (i, shown, colour)
        # two bands of one colour, two viewports tall each: the parts repeat
        same = '<div style="height:2000px;background:rgb(10,200,30)"></div>' * 2
        (tmp_path / "same.html").write_text(f'<html><body style="margin:0">{same}</body></html>')
        tab.goto(base + "same.html")
        problems = check_report.paged_screenshot(tab, tmp_path / "same.png")
        assert any("blank" in p or "the same image" in p for p in problems)


def test_whirl_axis_shows_the_contact_phase_not_the_flight_spike():
    """A journal that flies past 1 um from the centre at 0.1 m/s (whirl rate v d / r^2, up to
    1e5 rad/s) and then rolls round the clearance at -300 rad/s: the axis spans the rolling."""
    import numpy as np
    from rotordrop.forms import whirl_rate
    from rotordrop.reporting.page import contact_whirl_limits
    c = 2e-4
    s = np.linspace(-1e-4, 1e-4, 2001)                 # flight: x = s, y = 1 um
    x, y = s, np.full_like(s, 1e-6)
    vx, vy = np.full_like(s, 0.1), np.zeros_like(s)
    angle = np.linspace(0, 3, 1000)                    # contact: on the clearance
    omega = -300.0
    x = np.concatenate([x, c * np.cos(omega * angle / 300)])
    y = np.concatenate([y, c * np.sin(omega * angle / 300)])
    vx = np.concatenate([vx, -c * omega * np.sin(omega * angle / 300)])
    vy = np.concatenate([vy, c * omega * np.cos(omega * angle / 300)])
    force = np.concatenate([np.zeros(2001), np.full(1000, 500.0)])
    whirl = whirl_rate(x, y, vx, vy)
    assert abs(whirl).max() > 9e4                      # the spike the axis must not follow
    low, high = contact_whirl_limits(whirl, force)
    assert low < omega < high and high - low < 2.0    # the contact's range with a margin of 1
    assert contact_whirl_limits(whirl, np.zeros_like(force)) is None


def test_runs_side_by_side_are_the_runs_alone(tmp_path, monkeypatch):
    """The report's drops run side by side on two processes (``recorded_runs``) are, row for
    row and metric for metric, what :func:`recorded` gives each alone in this process, their
    recordings on the site where asked; a second build reads them all from the cache."""
    import numpy as np
    from rotordrop.reporting import runs as report_runs
    runs = {"paper": dict(duration=0.02, record_every=100, control="velocity", force=40.0),
            "flywheel": dict(duration=0.02, record_every=100, interval_s=1e-3, on_site=False,
                             rotor="flywheel", control="none", force=0.0)}
    together = report_runs.recorded_runs(tmp_path / "two", runs, workers=2)
    assert list(together) == ["paper", "flywheel"]
    for name, keywords in runs.items():
        alone = report_runs.recorded(tmp_path / "one", name, **keywords)
        assert np.array_equal(together[name].records, alone.records)
        for key in ("max_radial_force_N", "mean_radial_force_N", "steps", "response_form",
                    "rrd"):
            assert together[name].metrics[key] == alone.metrics[key], (name, key)
    assert (tmp_path / "two" / "runs" / "paper.rrd").stat().st_size > 0
    assert not (tmp_path / "two" / "runs" / "flywheel.rrd").exists()

    def no_run(*args, **kwargs):
        raise AssertionError("a cached run was run again")
    monkeypatch.setattr(report_runs, "simulate", no_run)
    again = report_runs.recorded_runs(tmp_path / "two", runs, workers=2)
    assert np.array_equal(again["paper"].records, together["paper"].records)
