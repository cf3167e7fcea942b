#!/usr/bin/env bash
# Run cmocka test binaries, show each one's result, and end with one summary
# line "unit: N passed, M failed". Exit status 1 if any test failed or any
# binary did not finish (crash, sanitizer report).
set -u
passed=0
failed=0
broken=0
for bin in "$@"; do
    out=$("$bin" 2>&1)
    rc=$?
    p=$(grep -oE '^\[  PASSED  \] [0-9]+' <<<"$out" | grep -oE '[0-9]+$' | tail -n1)
    f=$(grep -oE '^\[  FAILED  \] [0-9]+' <<<"$out" | grep -oE '[0-9]+$' | tail -n1)
    p=${p:-0}
    f=${f:-0}
    passed=$((passed + p))
    failed=$((failed + f))
    if [ "$rc" -ne 0 ] || [ "$f" -ne 0 ] || [ "$p" -eq 0 ]; then
        echo "$out"
        echo "FAIL $(basename "$bin"): $p passed, $f failed, exit $rc"
        [ "$f" -eq 0 ] && broken=$((broken + 1))
    else
        printf '  %-28s %3d passed\n' "$(basename "$bin")" "$p"
    fi
done
echo "unit: $passed passed, $((failed + broken)) failed"
[ -n "${RESULTS_FILE:-}" ] && echo "unit $passed $((failed + broken))" >> "$RESULTS_FILE"
[ "$failed" -eq 0 ] && [ "$broken" -eq 0 ]
