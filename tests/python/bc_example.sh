#!/usr/bin/env bash
# examples/python/train_bc.py at a tiny size, the whole loop in Python:
# usage: bc_example.sh LOOKAT PYTHON PYTHONPATH EXAMPLE
set -euo pipefail
lookat=$1 python=$2 pythonpath=$3 example=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$lookat" collect --task pick_place --episodes 3 --image 8x8 --out "$dir/pp.h5" >/dev/null
PYTHONPATH="$pythonpath" PYTHONDONTWRITEBYTECODE=1 "$python" "$example" "$dir/pp.h5" --steps 200 --episodes 2 \
  --envs 2 --max-steps 150
