#!/usr/bin/env bash
# Headless-browser check: screenshots of reports/index.html and of the MLflow UI of a smoke run.
#
#   scripts/browser_check.sh [--reports reports/index.html] [--out outputs/screenshots]
#                            [--experiment NAME] [--keep]
#
# Installs Chromium from Debian's packages if it is missing (apt-get, as root or through sudo),
# then runs scripts/browser_check.py with the project's .venv. Not part of the pytest suite.
set -euo pipefail
cd "$(dirname "$0")/.."

find_chromium() { command -v chromium || command -v chromium-browser || true; }

if [[ -z "$(find_chromium)" ]]; then
  if [[ "$(id -u)" == 0 ]]; then SUDO=(); else SUDO=(sudo); fi
  echo "chromium not found: installing Debian's package" >&2
  "${SUDO[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -q --no-install-recommends \
    chromium fonts-dejavu-core
fi
CHROMIUM="$(find_chromium)"
if [[ -z "$CHROMIUM" ]]; then
  echo "error: chromium is still missing after apt-get install" >&2
  exit 2
fi

exec .venv/bin/python scripts/browser_check.py --chromium "$CHROMIUM" "$@"
