#!/usr/bin/env bash
# The README's main job: install the dependencies, build, run `intentsim demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
build/apps/intentsim demo --out "${1:-out/demo}" --force
