#!/usr/bin/env bash
# Beyond the paper on top of a finished study: the list of its jobs is
# scripts/beyond.py (its docstring names the parts, STEPS and the settings),
# run by scripts/study_driver.py.
#   scripts/beyond.sh STUDY [OUT]          (default OUT: STUDY/beyond)
exec python3 "$(dirname "$0")/beyond.py" "$@"
