#!/usr/bin/env bash
# The main job: set up, then run the simulated orchard demo (`orchard-nav demo`).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/bootstrap.sh
VENV="${ORCHARD_VENV:-$here/.venv}"
exec "$VENV/bin/orchard-nav" demo "$@"
