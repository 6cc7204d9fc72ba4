#!/usr/bin/env bash
# Issue 28: the harness shows a case that an Unsupported rhi::Error escaped as skipped, with the
# feature as its reason (exit 77, counted apart from passes by ctest and check_test_ran.py); an
# Unsupported error a case expects passes; any other escaping error, or a failure beside the
# Unsupported one, fails. Usage: unsupported_probe.sh <hm_harness_selftest>
set -u
bin=$1
unset HM_TEST_RAN_LOG
status=0
probe() {  # <case> <wanted exit code, or "fail": neither 0 nor 77> [<text the output must hold>]
    local out rc
    out=$("$bin" "$1" -w NoTests 2>&1)
    rc=$?
    if { [ "$2" = fail ] && { [ "$rc" -eq 0 ] || [ "$rc" -eq 77 ]; }; } || { [ "$2" != fail ] && [ "$rc" -ne "$2" ]; }; then
        echo "FAIL: '$1' exited $rc, wanted $2"
        echo "$out"
        status=1
    elif [ -n "${3:-}" ] && ! grep -qF -- "$3" <<<"$out"; then
        echo "FAIL: '$1' exited $rc but its output lacks '$3'"
        echo "$out"
        status=1
    else
        echo "ok: '$1' exited $rc"
    fi
}
probe "harness probe: an Unsupported error escapes" 77 "SKIPPED: harness probe: an Unsupported error escapes: Unsupported: depth clamp"
probe "harness probe: an Unsupported error is expected" 0
probe "harness probe: a Misuse error escapes" fail "rhi::Error Misuse: probe: misuse"
probe "harness probe: an Unsupported error escapes after a failure" fail
exit $status
