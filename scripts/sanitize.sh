#!/usr/bin/env bash
# The test suite under sanitizers (CI runs both; see docs/reliability.md, "The checks"):
#   scripts/sanitize.sh asan   the unit-labelled suite under AddressSanitizer
#                              + UndefinedBehaviorSanitizer (preset debug)
#   scripts/sanitize.sh tsan   the multi-threaded parts under ThreadSanitizer
#                              (preset tsan): thread pool, environment batch,
#                              vector task environment, target cache,
#                              feature pipeline, batched executor
#   scripts/sanitize.sh all    both
# Any sanitizer report fails the run (halt_on_error); suppressions only
# cover uninstrumented system libraries (scripts/sanitizers/*.supp).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitizers/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/scripts/sanitizers/tsan.supp"
export OMP_WAIT_POLICY=PASSIVE OMP_NUM_THREADS=1

# The tests that start threads (gtest names, for ctest -R).
THREADED='^(ThreadPoolTest|EnvTest|TaskEnvTest|TaskTargetCacheTest|FeatureTest|ExecutorTest)\.'

asan() {
  local t0=$SECONDS
  cmake --preset debug >/dev/null
  cmake --build --preset debug --target nmc_tests nmc_nn_tests nmc  # nmc: the CLI flag checks
  local t1=$SECONDS
  # The shipped-model regression compares answers exactly as recorded by a
  # release build; -O1 code may round differently, so it runs in release only.
  ctest --preset debug --timeout 600 -E 'ShippedModelsTest\.Reproduce'
  echo "sanitize asan: build $((t1 - t0)) s, unit suite $((SECONDS - t1)) s"
}

tsan() {
  local t0=$SECONDS
  cmake --preset tsan >/dev/null
  cmake --build --preset tsan --target nmc_tests nmc_nn_tests
  local t1=$SECONDS
  (cd build/tsan && ctest -R "$THREADED" -L unit --output-on-failure -j 2 --timeout 600)
  echo "sanitize tsan: build $((t1 - t0)) s, threaded tests $((SECONDS - t1)) s"
}

case "${1:-all}" in
  asan) asan ;;
  tsan) tsan ;;
  all) asan; tsan ;;
  *) echo "usage: scripts/sanitize.sh asan|tsan|all" >&2; exit 2 ;;
esac
