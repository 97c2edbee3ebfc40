#!/usr/bin/env bash
# Test suite: set up .venv with the test, third-party and cluster extras, then run ruff and pytest
# on every core (pytest-xdist, one worker per core; "-n 0" among the arguments runs one process).
# Exit code 5 (no tests collected) is reported as a failure: a suite that runs nothing must not
# pass silently.
set -uo pipefail
cd "$(dirname "$0")"
source scripts/venv.sh test,thirdparty,cluster || exit 1
# Headless Chromium for the browser tests (the reports, the cockpit): Debian's packages, installed
# only when missing and only as root (elsewhere those tests skip and say why).
if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver; } \
      >/dev/null 2>&1 || echo "test.sh: chromium could not be installed; the browser tests will skip" >&2
  fi
fi
.venv/bin/ruff check . || exit 1
workers=$(nproc 2>/dev/null || echo 1)
# loadgroup: the tests of a file with module fixtures share a worker, and so do the wall-clock tests
# (tests/conftest.py); later arguments (-n, --dist) override these.
.venv/bin/python -m pytest -q -n "$workers" --dist loadgroup "$@"
rc=$?
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
