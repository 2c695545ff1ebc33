# Shared by the CLI checks (cli_test.sh, cli_files_test.sh); sourced, with
# $nmc the binary under test and $fails the failure count.

# expect_error "what must appear in the message" nmc-arguments...
# The command must fail cleanly: exit 2 (bad input) or one of CLI11's
# parse-error codes, never 0, 1 (an unexpected library error), 3 (an
# internal check) or a signal, and say `want`.
expect_error() {
  local want="$1"
  shift
  local out rc
  out=$(OMP_WAIT_POLICY=PASSIVE "$nmc" "$@" 2>&1)
  rc=$?
  if [ "$rc" -eq 0 ] || [ "$rc" -eq 1 ] || [ "$rc" -eq 3 ] || [ "$rc" -ge 128 ] ||
     ! grep -qF -- "$want" <<<"$out"; then
    echo "FAIL: nmc $* (exit $rc) should fail cleanly naming '$want'; said: $(head -c 300 <<<"$out")"
    fails=$((fails + 1))
  fi
}
