#!/usr/bin/env bash
# The whole test suite, in the environment ./run sets up: ruff over the repository, mypy over the
# packages' libraries and nodes (mypy.ini: strict on the pure libraries), then
# `colcon test` over every package (each package's pytest suite; tests/ holds the system tests as
# the package fb_system_tests), then one closing line that adds up every package's results.
# Extra arguments go to colcon test, e.g. scripts/test.sh --packages-select fb_sim
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

status=0
echo "== ruff check"
if ! ruff check .; then status=1; fi
echo "== ruff format --check"
if ! ruff format --check .; then status=1; fi
echo "== mypy"
# mypy.ini says what is checked and how strictly; its last line is the one-line summary.
if ! mypy; then status=1; fi

echo "== colcon test"
rm -rf "$ROOT"/build/*/pytest.xml
# Sequential: the system tests start real processes and time DDS exchanges on a 2-core machine.
colcon test --executor sequential --event-handlers console_direct+ \
  --pytest-args -q -p no:cacheprovider "$@" || status=1
colcon test-result --all >/dev/null 2>&1 || status=1

python - "$ROOT/build" <<'EOF' || status=1
"""Add up the JUnit results that colcon test left in build/<package>/pytest.xml."""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

totals = {"passed": 0, "failed": 0, "skipped": 0}
files = sorted(Path(sys.argv[1]).glob("*/pytest.xml"))
for path in files:
    root = ET.parse(path).getroot()
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
    for suite in suites:
        tests = int(suite.get("tests", 0))
        failed = int(suite.get("failures", 0)) + int(suite.get("errors", 0))
        skipped = int(suite.get("skipped", 0))
        totals["passed"] += tests - failed - skipped
        totals["failed"] += failed
        totals["skipped"] += skipped
    print(f"   {path.parent.name}: see {path}")
if not files:
    print("no test results found: colcon test ran no package tests")
    sys.exit(1)
print(f"fb: {totals['passed']} passed, {totals['failed']} failed, {totals['skipped']} skipped")
sys.exit(1 if totals["failed"] or totals["passed"] == 0 else 0)
EOF
exit $status
