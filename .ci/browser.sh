#!/usr/bin/env bash
# The browser test (tests/browser.rs) drives Debian's Chromium through chromedriver.
set -euo pipefail
if ! command -v chromedriver >/dev/null || ! [ -x /usr/bin/chromium ]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium chromium-driver
fi
