#!/usr/bin/env bash
# Set rockflex up on a fresh machine: the system libraries OpenSeesPy needs (for the
# peer comparison) and the package itself. `--test` adds the test dependencies.
set -euo pipefail
cd "$(dirname "$0")/.."
if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = "0" ]; then
    if ! ldconfig -p 2>/dev/null | grep -q "liblapack.so.3"; then
        apt-get update -qq && apt-get install -y -qq libblas3 liblapack3 >/dev/null
    fi
fi
extras=""
if [ "${1:-}" = "--test" ]; then extras="[test]"; fi
python -m pip install -q -e ".${extras}"
