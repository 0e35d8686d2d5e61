#!/usr/bin/env bash
# The package outside the checkout, as a user installs it (issue 12): a copy of the repository in
# a temporary directory, a fresh virtual environment, `pip install -c constraints.txt <copy>`
# (not editable: the package reads the data its build copied in), then
# `replicate point paper A 1.43` from an empty directory (the paper case the package ships), which
# must give a chaotic point.
#
#   bash .ci/check_install.sh    # CI_PYTHON=python3.11 to choose the interpreter
#
# The point compiles its kernels into an empty numba cache of its own, unless CHECK_NUMBA_CACHE_DIR
# names a cache to load them from: .ci/run passes the one its warm-up fills from the checkout, and
# CHECK_WAIT_FOR (a file) makes the point wait until that warm-up has written it. The kernels are
# cached under their path inside the package and their sources' contents
# (replicate.ode.cache.PackageCacheLocator), so the installed copy finds what the checkout
# compiled: about 55 CPU s less, in the part of CI that runs before the parallel stages. The
# installed copy then runs kernels compiled from the checkout's identical sources; compiling
# from site-packages itself is what the check does without CHECK_NUMBA_CACHE_DIR.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PYTHON="${CI_PYTHON:-python3}"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

# What a clone holds that the build reads; not the checkout's venv, results or caches.
mkdir "$WORK/copy"
for part in pyproject.toml setup.py MANIFEST.in README.md LICENSE src data workflow; do
    cp -r "$ROOT/$part" "$WORK/copy/"
done
find "$WORK/copy" -name __pycache__ -prune -exec rm -rf {} + -o -name '*.egg-info' -prune -exec rm -rf {} +

# Byte code written on first import (see .ci/run: the CI machine sets PYTHONDONTWRITEBYTECODE).
unset PYTHONDONTWRITEBYTECODE
"$PYTHON" -m venv "$WORK/venv"
# --no-compile: only the modules the point imports get their byte code (on import), not every
# module of every distribution (half of pip's CPU time here); what is installed is the same.
"$WORK/venv/bin/pip" install --quiet --no-compile -c "$ROOT/constraints.txt" "$WORK/copy"

# From an empty directory: the package finds the paper case it ships (and says which file it read).
if [[ -n "${CHECK_WAIT_FOR:-}" ]]; then
    waited=0
    while [[ ! -e "$CHECK_WAIT_FOR" ]]; do
        if ((waited >= 1800)); then
            echo "CHECK_WAIT_FOR: $CHECK_WAIT_FOR did not appear within 1800 s"
            exit 1
        fi
        sleep 1
        waited=$((waited + 1))
    done
fi
mkdir "$WORK/user"
cd "$WORK/user"
NUMBA_CACHE_DIR="${CHECK_NUMBA_CACHE_DIR:-$WORK/numba-cache}" MPLBACKEND=Agg \
    "$WORK/venv/bin/replicate" point paper A 1.43 --json >"$WORK/point.json"
cat "$WORK/point.json"
"$WORK/venv/bin/python" - "$WORK/point.json" <<'PY'
import json, sys
point = json.load(open(sys.argv[1]))
assert point["motion_class"] == "chaotic", f"expected a chaotic point, got {point['motion_class']}"
assert "site-packages" in __import__("replicate").__file__
assert "site-packages" in point["case_file"], f"not the packaged case: {point['case_file']}"
print("installed package, empty directory: replicate point paper A 1.43 reads the packaged case "
      f"({point['case_file']}) and is chaotic")
PY
