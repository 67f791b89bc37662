#!/usr/bin/env bash
# Installs what the glTF tests run besides cargo: Debian's Blender (the modder's client, with
# the NumPy its glTF add-on imports) and the Khronos glTF validator and three.js from npm (pinned by
# tests/gltf-validator/ and tests/threejs/ package-lock.json); for the viewer, Debian's chromium
# (driven headless by playwright-core from tests/viewer/, which downloads no browser) and the
# three.js release whose files crates/retroanim-view embeds (pinned by its package-lock.json);
# and the Python package's virtualenv (target/py-venv: maturin, pytest, numpy,
# retro-data-structures from PyPI, pinned by crates/retroanim-py/tests/requirements.txt).
# Idempotent: quick when everything is there.
set -euo pipefail
cd "$(dirname "$0")/.."

apt_packages=(blender python3-numpy chromium)
missing=()
for p in "${apt_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if ((${#missing[@]})); then
    echo "== apt: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update
    apt-get install -y --no-install-recommends "${missing[@]}"
else
    echo "== apt: ${apt_packages[*]} already installed"
fi
blender --version 2>/dev/null | head -n 1
chromium --version 2>/dev/null | head -n 1

# Each folder pins one npm package in its package-lock.json; `npm ci` only when it is missing
# or at another version.
for spec in tests/gltf-validator:gltf-validator tests/threejs:three crates/retroanim-view:three \
    tests/viewer:playwright-core; do
    dir=${spec%%:*}
    pkg=${spec##*:}
    want=$(node -e "console.log(require('./$dir/package-lock.json').packages['node_modules/$pkg'].version)")
    have=$(node -e "try { console.log(require('./$dir/node_modules/$pkg/package.json').version) } catch (e) { console.log('') }")
    if [[ "$have" == "$want" ]]; then
        echo "== npm: $pkg $have already installed in $dir"
    else
        echo "== npm: installing $pkg $want in $dir"
        (cd "$dir" && npm ci --no-audit --no-fund)
    fi
done

# The Python package's build and test tools, in a virtualenv of the machine's CPython (pip
# leaves pinned packages that are already there alone).
venv=target/py-venv
if [[ ! -x "$venv/bin/python" ]]; then
    echo "== python: creating $venv"
    python3 -m venv "$venv"
fi
echo "== pip: crates/retroanim-py/tests/requirements.txt"
"$venv/bin/pip" install --quiet --disable-pip-version-check -r crates/retroanim-py/tests/requirements.txt
