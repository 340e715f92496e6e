#!/usr/bin/env python3
"""The study's web page in a real browser, opened from file:// in headless Chromium: a committed study
(results/occlusion) copied and its page written again by `lookat study --report-only`, and the committed pages of
results/cpu and results/occlusion as a clone has them. In each: no console errors, every video loads with a
duration, Table I holds summary.json's numbers, a cell's link leads to its videos, and the screenshot is not blank."""
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from devtools import Browser, VIDEO_DURATIONS, png_ink  # noqa: E402


def check_page(study, screenshot):
    """The page of the study folder `study` in Chromium: a list of failures and a line of what was seen."""
    page = study / "report" / "index.html"
    if not page.exists():
        return [f"{page} is missing: run lookat study --config {study / 'study.yaml'} --out {study} --report-only"], ""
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
    screenshot.write_bytes(shot)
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
    size = sum(f.stat().st_size for f in (study / "report").rglob("*") if f.is_file())
    seen = (f"{len(durations)} videos with durations {min(durations or [0]):.1f}-{max(durations or [0]):.1f} s, "
            f"{len(rows)} rows of Table I as summary.json says, {size / 1e6:.1f} MB; {ink:.2f} of the screenshot inked")
    return [f"{page}: {f}" for f in failures], seen


lookat, source = sys.argv[1], pathlib.Path(sys.argv[2])
failures, seen = [], []
with tempfile.TemporaryDirectory() as tmp:
    study = pathlib.Path(tmp) / "occlusion"
    # As a clone has it: without the page, and without the data and logs of a local run.
    shutil.copytree(source / "results" / "occlusion", study,
                    ignore=shutil.ignore_patterns("report", "data", "logs", "bin", "binary.json", "stages.json"))
    subprocess.run([lookat, "study", "--config", str(study / "study.yaml"), "--out", str(study), "--report-only"],
                   check=True, stdout=subprocess.DEVNULL, timeout=300)
    made = [name for name in ("data", "logs", "bin", "binary.json") if (study / name).exists()]
    if made:  # --report-only runs nothing: it freezes no binary and makes no folder of the stages
        failures.append(f"--report-only made {made}")
    pages = [("occlusion, written again", study)] + [(f"{name}, as committed", source / "results" / name)
                                                    for name in ("cpu", "occlusion")]
    for i, (name, folder) in enumerate(pages):
        page_failures, what = check_page(folder, pathlib.Path(tmp) / f"page_{i}.png")
        failures += page_failures
        seen.append(f"{name}: {what}")
if failures:
    sys.exit("\n".join(failures))
print("the study's page opens in Chromium: " + "; ".join(seen))
