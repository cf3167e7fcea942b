#!/usr/bin/env bash
# Install the Debian packages listed in tools/debian-packages.txt that are not
# installed yet. Idempotent: when everything is present it only checks with
# dpkg-query and touches nothing. Needs root (or sudo) only when something is
# missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
list="$here/debian-packages.txt"
[ -r "$list" ] || { echo "deps: cannot read $list" >&2; exit 2; }

missing=()
while read -r pkg _; do
    case "$pkg" in ''|'#'*) continue ;; esac
    status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
    [ "$status" = installed ] || missing+=("$pkg")
done < "$list"

if [ ${#missing[@]} -eq 0 ]; then
    echo "deps: all $(grep -cvE '^[[:space:]]*(#|$)' "$list") Debian packages present"
    exit 0
fi

echo "deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
    sudo=()
elif command -v sudo >/dev/null 2>&1; then
    sudo=(sudo)
else
    echo "deps: need root to run: apt-get install ${missing[*]}" >&2
    exit 2
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "deps: done"
