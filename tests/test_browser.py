"""The HTML reports in a real browser: headless Chromium (Debian's ``chromium``), driven by Playwright.

Loads the gallery index, every full report and every report without code (the supplement). Fails
on a JavaScript error, a failed request, a broken image or a broken link between reports, and
saves a screenshot of the index as ``reports/index_screenshot.png``. Without Chromium the test
is skipped locally; under CI (``CI=true``) a missing browser is a failure (``.ci/run`` installs it).
"""

from __future__ import annotations

from pathlib import Path
from urllib.parse import urlparse

import pytest
from servers import check_page as _check_page
from servers import serve_folder
from servers import visit as _visit

from dak.io.config import REPORTS_DIR

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def served(built_report):
    """The report served over HTTP on the loopback interface (fonts and scripts load as on a web server)."""
    with serve_folder(built_report) as url:
        yield url, built_report


@pytest.mark.xdist_group("report")
def test_index_and_every_report_load_cleanly(browser, served):
    root_url, built_report = served
    page, problems = _visit(browser, f"{root_url}/index.html")
    problems = _check_page(page, problems, built_report, root_url)
    if page.evaluate("() => /\\$[^$]+\\$/.test(document.body.innerText)"):
        problems.append("index.html: TeX in a title (the index has no MathJax)")
    links = sorted(
        set(page.evaluate("() => Array.from(document.querySelectorAll('a[href$=\".html\"]')).map(a => a.href)"))
    )
    cards = page.evaluate(
        "() => Array.from(document.querySelectorAll('.card')).map(c => [c.querySelector('h2').innerText, "
        "c.querySelector('img') ? c.querySelector('img').naturalWidth : 0])"
    )
    verdicts = page.evaluate(
        "() => Array.from(document.querySelectorAll('table.claims tbody tr')).map(r => "
        "[r.cells[4].innerText, getComputedStyle(r).backgroundColor])"
    )
    REPORTS_DIR.mkdir(exist_ok=True)
    shot = REPORTS_DIR / "index_screenshot.png"  # git-ignored; never inside the shared build, which must stay as built
    page.screenshot(path=str(shot), full_page=True)
    page.close()
    rendered = list((built_report / "html").glob("*.html")) + list(
        (built_report / "html" / "supplement").glob("*.html")
    )
    assert len(links) == len(rendered) == 2 * len(cards)
    thumbnails = list((built_report / "html" / "thumbs").glob("*.png"))
    assert thumbnails and sum(width > 0 for _, width in cards) == len(thumbnails)  # every key figure shows
    colours = {verdict: set() for verdict, _ in verdicts}
    for verdict, colour in verdicts:
        colours[verdict].add(colour)
    assert {"reproduced", "differs"} <= set(colours) and all(len(c) == 1 for c in colours.values())
    assert colours["reproduced"] != colours["differs"]  # one colour per verdict
    for url in links:
        page, found = _visit(browser, url)
        problems += [f"{Path(urlparse(url).path).name}: {p}" for p in _check_page(page, found, built_report, root_url)]
        rendered_math = page.evaluate(
            "() => document.querySelectorAll('.MathJax, .MathJax_CHTML, mjx-container').length"
        )
        has_tex = page.evaluate("() => /\\$[^$]+\\$/.test(document.body.innerText)")
        if "/supplement/" in url and page.evaluate("() => document.querySelectorAll('.jp-CodeCell .highlight').length"):
            problems.append(f"{url}: the supplement shows code")
        if has_tex:
            problems.append(f"{Path(urlparse(url).path).name}: TeX left untypeset ({rendered_math} formulas rendered)")
        page.close()
    assert problems == [], "\n".join(problems)
    assert shot.stat().st_size > 10_000
