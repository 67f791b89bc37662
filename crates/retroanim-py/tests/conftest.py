"""Shared paths and helpers: the repository's test vectors and the `retroanim` CLI binary the
tests compare against (the one `cargo test` builds, or $RETROANIM_CLI)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests-data"
# The ANIM sets and the game of each.
ANIM_SETS = [("vectors", "mp1"), ("vectors-echoes", "mp2")]
CHARACTER_SETS = [("vectors-character", "mp1"), ("vectors-echoes-character", "mp2")]


def read(set_name, file):
    return (DATA / set_name / file).read_bytes()


def load_json(set_name, file):
    return json.loads((DATA / set_name / file).read_text())


def cases(set_name, kind=None):
    manifest = load_json(set_name, "manifest.json")
    return [c for c in manifest["cases"] if kind is None or c["kind"] == kind]


def anim_cases(set_name):
    """Every well-formed ANIM case of a set."""
    return [c for c in cases(set_name) if c["kind"] not in ("malformed", "cinf")]


def params(sets, pick):
    """pytest parameters (set, game, case) for every case `pick` returns, named set/case."""
    return [
        pytest.param(s, g, c, id=f"{s}/{c['name']}") for s, g in sets for c in pick(s)
    ]


def cli_path():
    """The CLI binary: $RETROANIM_CLI, else the workspace's release or debug build, else a
    debug build made now."""
    env = os.environ.get("RETROANIM_CLI")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "retroanim"
        if p.exists():
            return p
    subprocess.run(["cargo", "build", "-p", "retroanim-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "retroanim"


@pytest.fixture(scope="session")
def cli():
    path = cli_path()

    def run(*args, check=True):
        r = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        if check:
            assert r.returncode == 0, f"retroanim {args}: {r.stderr}"
        return r

    return run
