#!/usr/bin/env bash
# The main job: sets everything up on a fresh machine, then runs the neuromech demo (on the
# project's own default model when no model is given).
# Usage: scripts/demo.sh [MODEL.osim] [--poses N] [--height M --mass KG]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup-env.sh"
exec neuromech demo "$@"
