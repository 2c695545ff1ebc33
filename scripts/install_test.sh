#!/usr/bin/env bash
# The install step from a user's side (ctest: install.demo): installs the
# build into a temporary prefix, then from another folder runs the
# installed nmc's demo (which must find the installed models by itself) and
# imports the installed Python package.   scripts/install_test.sh BUILD_DIR
set -euo pipefail
build="${1:?usage: install_test.sh BUILD_DIR}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
[ -x "$tmp/prefix/bin/nmc" ] || { echo "FAIL: no bin/nmc installed"; exit 1; }
[ -f "$tmp/prefix/share/nmc/models/manifest.json" ] || { echo "FAIL: no models installed"; exit 1; }
mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
OMP_WAIT_POLICY=PASSIVE "$tmp/prefix/bin/nmc" demo --questions 1 --out demo > demo.log 2>&1 ||
  { tail -5 demo.log; echo "FAIL: the installed demo"; exit 1; }
# It found the installed models, not the source tree's (nmc says which).
grep -qF "models: $tmp/prefix/share/nmc/models" demo.log ||
  { grep models: demo.log; echo "FAIL: the installed nmc did not use the installed models"; exit 1; }
[ -f demo/index.html ] || { echo "FAIL: no demo/index.html"; exit 1; }
pkg=$(find "$tmp/prefix" -name __init__.py -path '*nmc/__init__.py' | head -1)
if [ -n "$pkg" ]; then
  PYTHONPATH=$(dirname "$(dirname "$pkg")") /usr/bin/python3 -c \
    "import nmc; h = nmc.House.generate(5); print('python ok:', h)" ||
    { echo "FAIL: the installed Python package"; exit 1; }
fi
echo "install test passed: $(cd "$tmp/prefix" && find . -type f | wc -l) files installed"
