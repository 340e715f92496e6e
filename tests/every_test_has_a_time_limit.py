#!/usr/bin/env python3
"""Fails when a test of the build has no TIMEOUT property, or not exactly one tier label (fast or slow),
or the fast tier holds fewer than 100 tests (ctest's JSON list of tests)."""
import json
import subprocess
import sys

ctest, build = sys.argv[1], sys.argv[2]
listing = subprocess.run([ctest, "--show-only=json-v1"], cwd=build, check=True, capture_output=True, text=True,
                         timeout=50)
tests = json.loads(listing.stdout)["tests"]
TIERS = {"fast", "slow"}
missing, untiered, fast = [], [], 0
for test in tests:
    properties = {p["name"]: p["value"] for p in test.get("properties", [])}
    limit = properties.get("TIMEOUT")
    if limit is None or float(limit) <= 0:
        missing.append(test["name"])
    tiers = TIERS.intersection(properties.get("LABELS", []))
    if len(tiers) != 1:
        untiered.append(test["name"])
    fast += tiers == {"fast"}
if len(tests) < 2:
    sys.exit(f"ctest listed {len(tests)} tests in {build}; expected the whole suite")
if missing:
    sys.exit("tests without a time limit (declare them with lookat_test or lookat_command_test in "
             "tests/CMakeLists.txt): " + ", ".join(missing))
if untiered:
    sys.exit("tests without exactly one tier label, fast or slow (TIER in tests/CMakeLists.txt): " + ", ".join(untiered))
if fast < 100:
    sys.exit(f"the fast tier holds {fast} tests; it should hold at least 100, of every module")
print(f"{len(tests)} tests, each with a time limit and a tier ({fast} fast)")
