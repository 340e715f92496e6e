#!/usr/bin/env bash
# Prints the venv of python/requirements.txt: $LOOKAT_VENV_ROOT (default
# ~/.cache/lookat) / venv-<first 12 hex digits of the file's SHA-256>. A second
# clone with the same file (CI's) finds the same venv; a changed file, a new one.
# `--ready` exits 1 unless scripts/install-deps.sh finished installing it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
key="$(sha256sum "$root/python/requirements.txt" | cut -c1-12)"
venv="${LOOKAT_VENV_ROOT:-$HOME/.cache/lookat}/venv-$key"
if [ "${1:-}" = "--ready" ] && [ ! -f "$venv/.lookat-complete" ]; then
  exit 1
fi
echo "$venv"
