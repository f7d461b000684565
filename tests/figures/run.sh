#!/usr/bin/env bash
# The paper's figures and the species line-up, rendered headless on llvmpipe by scripts/figures,
# then checked by check_figures.py against the copies docs/images shows.
# Usage: run.sh CLI SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
ANEMONE_CLI="$cli" "$source/scripts/figures" "$work" > "$work/log.txt"
/usr/bin/python3 "$source/tests/figures/check_figures.py" "$work" "$source/docs/images"
