#!/usr/bin/env bash
# Build the documentation site strictly into site/ (`serve`: serve it at 127.0.0.1:8000
# and rebuild on edits). Installs the docs extra first; the tutorial notebooks are
# executed during the build, so a cell that raises fails it, as does a broken link.
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install -q -e ".[docs]"
export NO_MKDOCS_2_WARNING=1
if [ "${1:-}" = "serve" ]; then
    exec python -m mkdocs serve --strict --dev-addr 127.0.0.1:8000
fi
python -m mkdocs build --strict "$@"
