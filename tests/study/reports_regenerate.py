#!/usr/bin/env python3
"""Every committed study's report regenerates byte for byte: a copy of each
results/<study> (laid out as in the clone, so that its relative paths hold) is
reported again with `lookat study --report-only`, and every committed file of
it must come out unchanged. Usage: reports_regenerate.py SOURCE_DIR LOOKAT"""
import filecmp
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

root, binary = Path(sys.argv[1]), sys.argv[2]
tracked = subprocess.run(["git", "-C", str(root), "ls-files", "results"], capture_output=True, text=True,
                         check=True).stdout.split()
studies = sorted({Path(p).parts[1] for p in tracked if Path(p).name == "study.yaml"})
changed = []
with tempfile.TemporaryDirectory() as work:
    # A repository of its own: the report names shipped policies by their path in the repository.
    subprocess.run(["git", "init", "-q", work], check=True)
    for study in studies:
        files = [p for p in tracked if Path(p).parts[1] == study]
        for p in files:
            (Path(work) / p).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / p, Path(work) / p)
        out = subprocess.run([binary, "study", "--config", f"results/{study}/study.yaml", "--out", f"results/{study}",
                              "--report-only"], cwd=work, capture_output=True, text=True, timeout=600)
        if out.returncode != 0:
            sys.exit(f"results/{study}: lookat study --report-only failed:\n{out.stderr}")
        changed += [p for p in files if not filecmp.cmp(root / p, Path(work) / p, shallow=False)]
        new = [str(f.relative_to(work)) for f in (Path(work) / "results" / study).rglob("*")
               if f.is_file() and str(f.relative_to(work)) not in files and "report" in f.parts[3:4]]
        changed += [f"{p} (new)" for p in new]
if changed:
    sys.exit("regenerated with --report-only, these committed files differ (commit the regenerated ones if the "
             "change is meant):\n  " + "\n  ".join(changed))
print(f"{len(studies)} committed studies regenerate byte for byte ({', '.join(studies)})")
