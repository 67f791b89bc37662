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
import os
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


def summarise(times, cpus):
    return {
        "median_s": round(statistics.median(times), 4),
        "best_s": round(min(times), 4),
        "worst_s": round(max(times), 4),
        "cpu_s_per_run": round(statistics.median(cpus), 4),
    }


def measure(f):
    """One run of `f`: wall seconds (or the seconds `f` returns, timed by itself) and CPU
    seconds (this process's threads and its children's)."""
    cpu = cpu_seconds()
    start = time.perf_counter()
    inner = f()
    wall = time.perf_counter() - start
    return (inner if isinstance(inner, float) else wall), cpu_seconds() - cpu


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

    anims = python_batch()  # warm-up: imports, first allocations
    keys = sum(a.channel_count * a.key_count for a in anims.values())
    del anims
    subprocess.run(
        ["cargo", "build", "--quiet", "--release", "-p", "retro-anim", "--example", "decode_pak"],
        cwd=ROOT, check=True,
    )
    example = ROOT / "target" / "release" / "examples" / "decode_pak"

    def rust():
        # Two runs, the better one: the first pays the new process's first allocations, which
        # the Python side (warmed up above) does not.
        out = subprocess.run([str(example), str(ARCHIVE), "2"], check=True, capture_output=True, text=True)
        r = json.loads(out.stdout)
        assert r["anims"] == COUNT and r["channel_keys"] == keys
        return r["best_s"]  # its own timing: without the process start and the file read

    def stats():
        subprocess.run([args.cli, "stats", "-q", str(ARCHIVE)], check=True, capture_output=True)

    names = {
        "python Pak.decode_anims (parallel, numpy)": python_batch,
        "python loop: Anim.from_bytes(r.data).decode()": python_loop,
        "rust batch::decode_anims (parallel)": rust,
        "cli retroanim stats -q (whole process)": stats,
    }
    runs = {n: ([], []) for n in names}
    # Rounds interleave the four, so that a change in the machine's other load hits all alike.
    for _ in range(args.runs):
        for n, f in names.items():
            wall, cpu = measure(f)
            runs[n][0].append(wall)
            runs[n][1].append(cpu / 2 if f is rust else cpu)
    results = {
        "archive": {"path": str(ARCHIVE.relative_to(ROOT)), "bytes": len(data), "anims": COUNT,
                    "channel_keys": keys},
        "runs": args.runs,
        "cpus": os.cpu_count(),
        **{n: summarise(*runs[n]) for n in names},
        "note": "rust: the better of two runs in one process; its cpu_s is half the process's "
        "(so it includes half its start and of reading the archive)",
    }
    py = results["python Pak.decode_anims (parallel, numpy)"]
    rs = results["rust batch::decode_anims (parallel)"]
    results["python / rust"] = {
        "wall": round(py["median_s"] / rs["median_s"], 3),
        "cpu": round(py["cpu_s_per_run"] / rs["cpu_s_per_run"], 3),
    }
    results["load average (1 min) at the end"] = round(os.getloadavg()[0], 2)
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
