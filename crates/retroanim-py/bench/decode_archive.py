"""Benchmark (not a test): decode every ANIM of a 2,000-ANIM archive from Python into numpy,
next to the same work in Rust and the CLI's `stats` on the same archive.

    cargo build --release -p retroanim-cli
    target/py-venv/bin/maturin build --release -m crates/retroanim-py/Cargo.toml -o target/wheels
    target/py-venv/bin/pip install --force-reinstall --no-deps target/wheels/retroanim-*.whl
    target/py-venv/bin/python crates/retroanim-py/bench/decode_archive.py

The archive is synthetic (no game data): 32 animations of 16-63 bones and 20-129 keys, smooth
rotations about random axes and translations on half the bones, encoded by the package at the
default budget, stored 2,000 times (zlib where the game's rule compresses) under distinct ids. It
is written once to target/bench/anims2000.pak and reused.
"""

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import retroanim as ra

ROOT = Path(__file__).resolve().parents[3]
ARCHIVE = ROOT / "target" / "bench" / "anims2000.pak"
COUNT = 2000
TEMPLATES = 32


def template(i):
    """One synthetic animation: bones 3.., smooth motion, every other bone translated."""
    rng = np.random.default_rng(1000 + i)
    bones = 16 + (i * 7) % 48
    keys = 20 + (i * 13) % 110
    t = np.linspace(0.0, 1.0, keys)[None, :, None]
    axis = rng.normal(size=(bones, 1, 3))
    axis /= np.linalg.norm(axis, axis=2, keepdims=True)
    phase = rng.uniform(0, 6, (bones, 1, 1))
    angle = 0.2 + rng.uniform(0.3, 1.5, (bones, 1, 1)) * np.sin(2 * np.pi * t + phase)
    rot = np.concatenate([np.cos(angle / 2), axis * np.sin(angle / 2)], axis=2)
    trans = rng.uniform(-1, 1, (bones, 1, 3)) + 0.2 * np.sin(2 * np.pi * t + phase)
    trans[1::2] = np.nan
    return ra.Animation(np.arange(3, 3 + bones), rot, trans, interval=1 / 30, looping=True)


def build_archive(path):
    started = time.perf_counter()
    anims = [ra.encode(template(i))[0] for i in range(TEMPLATES)]
    pak = ra.Pak.build([("ANIM", 0x40000000 + n, anims[n % TEMPLATES]) for n in range(COUNT)])
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(pak.to_bytes())
    tmp.replace(path)
    print(f"built {path} in {time.perf_counter() - started:.1f} s", file=sys.stderr)


def cpu_seconds():
    """CPU time of this process (every thread) and of its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def timed(f, runs):
    """Wall-clock median, best and worst over `runs`, and the mean CPU seconds per run (which
    another load on the machine changes far less than the wall clock)."""
    times = []
    cpu = cpu_seconds()
    for _ in range(runs):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return {
        "median_s": round(statistics.median(times), 4),
        "best_s": round(min(times), 4),
        "worst_s": round(max(times), 4),
        "cpu_s_per_run": round((cpu_seconds() - cpu) / runs, 4),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=9)
    p.add_argument("--cli", default=str(ROOT / "target" / "release" / "retroanim"))
    args = p.parse_args()
    if not ARCHIVE.exists():
        build_archive(ARCHIVE)
    data = ARCHIVE.read_bytes()

    def python_batch():
        anims = ra.Pak.from_bytes(data).decode_anims()
        assert len(anims) == COUNT
        return anims

    def python_loop():
        pak = ra.Pak.from_bytes(data)
        out = [ra.Anim.from_bytes(r.data, game=pak.game).decode() for r in pak if r.type == "ANIM"]
        assert len(out) == COUNT

    anims = python_batch()
    keys = sum(a.channel_count * a.key_count for a in anims.values())
    results = {
        "archive": {"path": str(ARCHIVE.relative_to(ROOT)), "bytes": len(data), "anims": COUNT,
                    "channel_keys": keys},
        "python Pak.decode_anims (parallel, numpy)": timed(python_batch, args.runs),
        "python loop: Anim.from_bytes(r.data).decode()": timed(python_loop, args.runs),
    }
    subprocess.run(
        ["cargo", "build", "--quiet", "--release", "-p", "retro-anim", "--example", "decode_pak"],
        cwd=ROOT, check=True,
    )
    cpu = cpu_seconds()
    rust = subprocess.run(
        [str(ROOT / "target" / "release" / "examples" / "decode_pak"), str(ARCHIVE), str(args.runs)],
        check=True, capture_output=True, text=True,
    )
    r = json.loads(rust.stdout)
    assert r["anims"] == COUNT and r["channel_keys"] == keys
    results["rust batch::decode_anims (parallel)"] = {
        **{k: round(r[k], 4) for k in ("median_s", "best_s", "worst_s")},
        "cpu_s_per_run": round((cpu_seconds() - cpu) / args.runs, 4),
    }
    results["cli retroanim stats -q (whole process)"] = timed(
        lambda: subprocess.run([args.cli, "stats", "-q", str(ARCHIVE)], check=True,
                               capture_output=True),
        args.runs,
    )
    py = results["python Pak.decode_anims (parallel, numpy)"]
    rs = results["rust batch::decode_anims (parallel)"]
    results["python / rust"] = {
        "wall": round(py["median_s"] / rs["median_s"], 3),
        "cpu": round(py["cpu_s_per_run"] / rs["cpu_s_per_run"], 3),
    }
    results["load average (1 min) at the end"] = round(__import__("os").getloadavg()[0], 2)
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
