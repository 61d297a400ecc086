"""report.html in a real browser (Debian's headless Chromium): it renders with no console error, the DOM
holds the verdict and every plot, and a screenshot shows the verdict's coloured box. `.ci/run` installs
Chromium when it is missing; where it cannot be installed this test is skipped and says why."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from certify.report import html_data, load_certificate, render_html
from tests.conftest import ROOT

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"]

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on this machine (`apt-get install chromium`; .ci/run installs it)"
)


def _browser(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", *args],
                          capture_output=True, text=True, timeout=120)


def test_report_renders_in_chromium(tmp_path):
    page = tmp_path / "report.html"
    # the committed certificate: its "plots" hold the simulation's time series, so every figure is drawn
    cert = load_certificate(ROOT / "reports" / "slotine-li-2link" / "certificate.json")
    html = render_html(html_data(cert))
    page.write_text(html)
    dom = _browser(tmp_path, "--enable-logging=stderr", "--v=0", "--dump-dom", page.as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert ":CONSOLE(" not in dom.stderr and "Uncaught" not in dom.stderr  # no console message at all
    assert 'id="verdict"' in dom.stdout and "Verdict:" in dom.stdout
    assert dom.stdout.count("<svg") == html.count("<svg") >= 3  # every plot reached the DOM
    shot = tmp_path / "report.png"
    r = _browser(tmp_path, "--window-size=1100,1400", f"--screenshot={shot}", page.as_uri())
    assert r.returncode == 0 and shot.stat().st_size > 10_000
    from PIL import Image

    img = Image.open(shot).convert("RGB")
    # the verdict box is tinted (certified: green, estimated: yellow); the page is not blank
    colours = img.crop((0, 0, img.width, 400)).getcolors(maxcolors=1 << 16) or []
    assert len(colours) > 20
    assert any(g > r + 5 and g > b for _, (r, g, b) in colours if (r, g, b) != (255, 255, 255))
