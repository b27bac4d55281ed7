#!/usr/bin/env bash
# The main job: sets everything up on a fresh machine, then runs `neuromech demo`: with no model,
# the single-leg balance experiment on the project's default model (tables and figures in
# neuromech-out/); with MODEL.osim, a model summary and a kinematics/dynamics demo.
# Usage: scripts/demo.sh [--out DIR] [--duration S] [--trials N] [--no-muscles] | [MODEL.osim]
# (scripts/demo.sh --help lists everything).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup-env.sh"
exec neuromech demo "$@"
