#!/usr/bin/env bash
# run.sh: the main job on a fresh machine: install what is missing, build, run the smoke
# campaign (config/smoke.yaml) and turn it into a report. Results go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
./scripts/build.sh
mkdir -p out
DROPRIG=build/src/cli/droprig
"$DROPRIG" campaign -c config/smoke.yaml -o out/smoke.h5 --force
"$DROPRIG" report out/smoke.h5 -o out/report --force
echo "report: out/report/report.html (and report.md, PNG plots, filmstrips, trials.csv)"
