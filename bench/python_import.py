#!/usr/bin/env python3
"""Benchmark (not a test): what `import lookat` costs a Python process, in the
interpreter that runs this (a venv where `pip install .` put lookat, or Debian's
Python with PYTHONPATH=build/python). Each of --runs fresh interpreters times
the import alone; the JSON gives the median and range, and, after the import,
the shared libraries mapped and the resident memory, with the CPU and whether
gymnasium (whose ids lookat registers on import) is installed. The target is
0.3 s. Run it on a quiet machine:

    python bench/python_import.py --runs 15
"""
import argparse
import json
import statistics
import subprocess
import sys

from python_bindings import cpu  # (it imports lookat into this process too; the timed imports are in fresh ones)

PROBE = r"""
import time
t = time.perf_counter()
import lookat
seconds = time.perf_counter() - t
libraries = {l.split()[-1] for l in open("/proc/self/maps") if ".so" in l.split()[-1]}
rss_kib = next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmRSS"))
print(seconds, len(libraries), rss_kib, any("libtorch" in l for l in libraries))
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_args()
    samples = []
    for _ in range(args.runs):
        out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True).stdout.split()
        samples.append((float(out[0]), int(out[1]), int(out[2]), out[3] == "True"))
    seconds = [s[0] for s in samples]
    try:
        import gymnasium  # noqa: F401
        gym = True
    except ImportError:
        gym = False
    print(json.dumps({
        "bench": "python_import", "cpu": cpu(), "python": sys.version.split()[0], "executable": sys.executable,
        "gymnasium_installed": gym, "runs": args.runs, "threads": "one interpreter at a time, its own threads",
        "import_s_median": round(statistics.median(seconds), 4), "import_s_min": round(min(seconds), 4),
        "import_s_max": round(max(seconds), 4), "shared_libraries_mapped": samples[-1][1],
        "rss_mib": round(samples[-1][2] / 1024, 1), "libtorch_mapped": samples[-1][3]}, indent=1))


if __name__ == "__main__":
    main()
