#!/usr/bin/env python3
"""Fails when a test of the build has no TIMEOUT property (ctest's JSON list of tests)."""
import json
import subprocess
import sys

ctest, build = sys.argv[1], sys.argv[2]
listing = subprocess.run([ctest, "--show-only=json-v1"], cwd=build, check=True, capture_output=True, text=True,
                         timeout=50)
tests = json.loads(listing.stdout)["tests"]
missing = []
for test in tests:
    limits = [p["value"] for p in test.get("properties", []) if p["name"] == "TIMEOUT"]
    if not limits or float(limits[0]) <= 0:
        missing.append(test["name"])
if len(tests) < 2:
    sys.exit(f"ctest listed {len(tests)} tests in {build}; expected the whole suite")
if missing:
    sys.exit("tests without a time limit (declare them with lookat_test or lookat_command_test in "
             "tests/CMakeLists.txt): " + ", ".join(missing))
print(f"{len(tests)} tests, each with a time limit")
