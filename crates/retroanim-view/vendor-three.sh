#!/usr/bin/env bash
# Refreshes assets/vendor/three/ from the pinned npm release after a version change in
# package.json: npm install (updates package-lock.json), then every file already vendored is
# copied again from node_modules/three (same path). To embed another three.js file, copy it
# here under its package path once and list it in src/assets.rs.
set -euo pipefail
cd "$(dirname "$0")"
npm install --no-audit --no-fund
(cd assets/vendor/three && find . -type f) | while read -r f; do
    cp "node_modules/three/$f" "assets/vendor/three/$f"
done
echo "assets/vendor/three/ now holds three $(node -p "require('./node_modules/three/package.json').version")"
