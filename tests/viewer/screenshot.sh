#!/usr/bin/env bash
# Regenerates crates/retroanim-view/screenshot.png (the README's picture of `retroanim view`):
# the browser test takes it while it checks the page, and keeps it with this variable set.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash .ci/install-deps.sh
RETROANIM_UPDATE_SCREENSHOT=1 cargo test -p retroanim-cli --test viewer_browser
echo "updated crates/retroanim-view/screenshot.png"
