#!/usr/bin/env python3
"""The study's web page in a real browser: a committed study (results/occlusion) is copied, its page written by
`lookat study --report-only`, and opened from file:// in headless Chromium. No console errors, every video loads with
a duration, Table I holds summary.json's numbers, a cell's link leads to its videos, and the screenshot is not blank."""
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from devtools import Browser, VIDEO_DURATIONS, png_ink  # noqa: E402

lookat, source = sys.argv[1], pathlib.Path(sys.argv[2])
with tempfile.TemporaryDirectory() as tmp:
    study = pathlib.Path(tmp) / "occlusion"
    shutil.copytree(source / "results" / "occlusion", study, ignore=shutil.ignore_patterns("report"))
    subprocess.run([lookat, "study", "--config", str(study / "study.yaml"), "--out", str(study), "--report-only"],
                   check=True, stdout=subprocess.DEVNULL, timeout=300)
    page = study / "report" / "index.html"
    summary = json.loads((study / "summary.json").read_text())
    browser = Browser()
    try:
        browser.open(page)
        durations = browser.evaluate(VIDEO_DURATIONS)
        rows = browser.evaluate("""[...document.querySelectorAll('table.table-one tr[data-task]')].map(r =>
            [r.dataset.task, r.dataset.space, r.dataset.camera, r.querySelector('td.success').textContent])""")
        cell_videos = browser.evaluate("""(() => {
            const link = document.querySelector('table.table-one tr[data-task] a');
            link.click();
            const cell = document.querySelector(location.hash);
            return [location.hash, cell ? cell.querySelectorAll('video').length : -1,
                    Math.round(cell.getBoundingClientRect().top)];
        })()""")
        shot = browser.screenshot()
        errors = list(browser.errors)
    finally:
        browser.close()
    (pathlib.Path(tmp) / "page.png").write_bytes(shot)
    failures = []
    if errors:
        failures.append(f"console errors: {errors}")
    if not durations or any(d is None or d <= 0 for d in durations):
        failures.append(f"videos without a duration: {durations}")
    expected = [[c["task"], c["space"], c["camera"],
                 f"{c['success_rate']:.2f} [{c['success_ci95'][0]:.2f}, {c['success_ci95'][1]:.2f}]"]
                for c in summary["cells"]]
    if rows != expected:
        failures.append(f"Table I {rows} is not summary.json's {expected}")
    if not cell_videos[0].startswith("#cell-") or cell_videos[1] < 1 or abs(cell_videos[2]) > 5:
        failures.append(f"the first cell's link did not show its videos: {cell_videos}")
    ink = png_ink(shot)
    if ink < 0.03:
        failures.append(f"the screenshot is (nearly) blank: {ink:.3f} of its pixels are not white")
    if failures:
        sys.exit("\n".join(failures))
    size = sum(f.stat().st_size for f in (study / "report").rglob("*") if f.is_file())
    print(f"the study's page opens in Chromium: {len(durations)} videos with durations "
          f"{min(durations):.1f}-{max(durations):.1f} s, {len(rows)} rows of Table I as summary.json says, "
          f"{size / 1e6:.1f} MB; {ink:.2f} of the screenshot inked")
