#!/usr/bin/env python3
"""lookat browse in a real browser: a small dataset (three expert demonstrations) and the saved rollout of a shipped
policy become pages, opened from file:// in headless Chromium. No console errors; the list holds every episode;
picking one loads its script and its video (a duration greater than zero) and draws its plots; the scrubber moves the
video; the rollout's page draws its predicted chunks; the screenshot is not blank; a second run reuses every episode."""
import pathlib
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from devtools import Browser, png_ink  # noqa: E402

lookat, source = sys.argv[1], pathlib.Path(sys.argv[2])


def run(*args):
    return subprocess.run([lookat, *map(str, args)], check=True, capture_output=True, text=True, timeout=600)


PICK_SECOND = """new Promise(done => {
  document.querySelector('#ep-1').click();
  const started = Date.now();
  (function wait() {
    const v = document.getElementById('video');
    if (v.src.endsWith('ep_1.mp4') && v.readyState >= 1) return done([v.duration, document.getElementById('title').textContent,
        document.querySelectorAll('#plot polyline').length]);
    if (Date.now() - started > 20000) return done([-1, document.getElementById('title').textContent, 0]);
    setTimeout(wait, 50);
  })();
})"""

SCRUB = """new Promise(done => {
  const s = document.getElementById('scrub'), v = document.getElementById('video');
  s.value = 40; s.dispatchEvent(new Event('input'));
  setTimeout(() => done([v.currentTime, document.getElementById('clock').textContent]), 300);
})"""

failures = []
with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    run("collect", "--task", "pick_place", "--episodes", 3, "--image", "32x32", "--out", tmp / "demos.h5")
    run("browse", tmp / "demos.h5", "--out", tmp / "page")
    # Stopped before the page was written: a second run keeps the finished episodes.
    video = tmp / "page" / "videos" / "ep_0.mp4"
    written = video.stat().st_mtime_ns
    (tmp / "page" / "index.html").unlink()
    run("browse", tmp / "demos.h5", "--out", tmp / "page")
    if video.stat().st_mtime_ns != written:
        failures.append("a second run wrote a finished episode again")
    run("eval", source / "tests" / "fixtures" / "format1_policies" / "pick_place_L_E", "--episodes", 1, "--seed", 3000000,
        "--save-rollouts", "--out", tmp / "eval")
    run("browse", tmp / "eval", "--out", tmp / "rollouts")
    browser = Browser()
    try:
        browser.open(tmp / "page" / "index.html")
        listed = browser.evaluate("document.querySelectorAll('#list li').length")
        duration, title, lines = browser.evaluate(PICK_SECOND)
        time_after_scrub, clock = browser.evaluate(SCRUB)
        shot = browser.screenshot()
        browser.open(tmp / "rollouts" / "index.html")
        chunk_lines = browser.evaluate("""new Promise(done => { const t0 = Date.now(); (function wait() {
            const n = document.querySelectorAll('#plot polyline[stroke^="rgba"]').length;
            if (n > 0 || Date.now() - t0 > 20000) return done(n); setTimeout(wait, 50); })(); })""")
        errors = list(browser.errors)
    finally:
        browser.close()
    if errors:
        failures.append(f"console errors: {errors}")
    if listed != 3:
        failures.append(f"the list holds {listed} episodes, not 3")
    if not duration or duration <= 0 or "episode 1" not in title or lines < 10:
        failures.append(f"picking episode 1 did not show it: duration {duration}, title {title!r}, {lines} plot lines")
    if abs(time_after_scrub - 40 / 50) > 0.05 or not clock.startswith("40 /"):
        failures.append(f"the scrubber did not move the video: {time_after_scrub} s, clock {clock!r}")
    if chunk_lines < 1:
        failures.append("the rollout's page drew no predicted chunks")
    ink = png_ink(shot)
    if ink < 0.03:
        failures.append(f"the screenshot is (nearly) blank: {ink:.3f}")
    try:
        run("browse", tmp / "demos.h5", "--out", tmp / "page")
        failures.append("a finished page was written again without --force")
    except subprocess.CalledProcessError as e:
        if "already exists; pass --force" not in e.stderr:
            failures.append(f"the refusal does not say what to do: {e.stderr}")
if failures:
    sys.exit("\n".join(failures))
print(f"lookat browse opens in Chromium: 3 episodes listed, episode 1's video {duration:.1f} s with {lines} plot lines, "
      f"the scrubber at {time_after_scrub:.2f} s, {chunk_lines} predicted chunks drawn, {ink:.2f} of the screenshot inked")
