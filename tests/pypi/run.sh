#!/usr/bin/env bash
# lookat on a Python user's own stack: `pip install .` into a fresh venv, whose
# other packages are PyPI's (torch, gymnasium, mujoco: python/requirements.txt's
# venv, reached through a .pth file so that nothing is downloaded here), then
# the tests of tests/pypi in it; `pip wheel .` and that wheel installed into a
# second venv, which imports it and passes Gymnasium's env checker on one env.
# Where scripts/install-deps.sh could not make the PyPI venv, prints SKIPPED
# with the reason (ctest reports the test as skipped, never as passed).
# Usage: tests/pypi/run.sh SOURCE_DIR LOOKAT_BINARY
set -euo pipefail
root="$(cd "$1" && pwd)"
binary="$2"
if ! deps="$("$root/scripts/python-env.sh" --ready)"; then
  echo "SKIPPED: no PyPI venv at $("$root/scripts/python-env.sh"): scripts/install-deps.sh could not reach PyPI" \
       "or was not run since python/requirements.txt changed"
  exit 0
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
site_of() { "$1" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])'; }
fresh_venv() {  # a venv without pip whose other packages are the PyPI venv's
  "$deps/bin/python" -m venv --without-pip "$1"
  site_of "$deps/bin/python" > "$(site_of "$1/bin/python")/lookat-pypi-deps.pth"
}
pip_for() { "$deps/bin/python" -m pip --disable-pip-version-check --python "$1/bin/python" "${@:2}"; }

fresh_venv "$work/first"
echo "== pip install . (build folder: build/pip, reused)"
pip_for "$work/first" install --no-build-isolation --no-deps --no-index "$root" -q
echo "== the tests of tests/pypi in that venv"
(cd "$work" && LOOKAT_BIN="$binary" LOOKAT_SOURCE_DIR="$root" "$work/first/bin/python" -m pytest -q -p no:cacheprovider \
   --timeout=300 "$root/tests/pypi")

echo "== pip wheel ., installed into a second venv"
pip_for "$work/first" wheel --no-build-isolation --no-deps --no-index -w "$work/dist" "$root" -q
fresh_venv "$work/second"
pip_for "$work/second" install --no-deps --no-index "$work"/dist/lookat-*.whl -q
(cd "$work" && "$work/second/bin/python" - <<'PY'
import gymnasium
from gymnasium.utils.env_checker import check_env

import lookat

assert lookat.__file__.startswith(__import__("sys").prefix), lookat.__file__  # the wheel's, not a build folder's
env = gymnasium.make("lookat/Microwave-L_AA-v0", obs="privileged")
check_env(env.unwrapped, skip_render_check=True)
print("the wheel installs and passes check_env")
PY
)
echo "lookat installs with pip and passes on PyPI's stack"
