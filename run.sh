#!/usr/bin/env bash
# Main job: set up .venv, build every FMU, fly upset scenario 1 on the co-simulation,
# write the MCAP log, figures and summary into out/ (override with OUT=dir).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/venv.sh ""   # the main dependencies only, no extras
OUT=${OUT:-out/scenario1}
.venv/bin/upset build
.venv/bin/upset run scenarios/s1_nagoya_deep_stall.toml --out "$OUT" "$@"
