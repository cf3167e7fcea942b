#!/usr/bin/env bash
# Run the standard-library unittest suite under tests/python and end with
# "python: N passed, M failed", with $PYTHON (default python3; Debian 12 has 3.11,
# which tomllib needs).
set -u
py=${PYTHON:-python3}
out=$("$py" -m unittest discover -s "$(dirname "$0")/python" 2>&1)
rc=$?
ran=$(grep -oE '^Ran [0-9]+ test' <<<"$out" | grep -oE '[0-9]+' || echo 0)
bad=$(grep -oE '(failures|errors)=[0-9]+' <<<"$out" | grep -oE '[0-9]+' | awk '{s += $1} END {print s + 0}')
bad=${bad:-0}
[ "$rc" -ne 0 ] && [ "$bad" -eq 0 ] && bad=1
[ "$rc" -ne 0 ] && echo "$out"
echo "python: $((ran - bad)) passed, $bad failed"
[ -n "${RESULTS_FILE:-}" ] && echo "python $((ran - bad)) $bad" >> "$RESULTS_FILE"
exit "$rc"
