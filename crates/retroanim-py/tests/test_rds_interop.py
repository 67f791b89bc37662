"""Interoperability with retro-data-structures 0.38.0, the library Prime randomizers and patchers
build on: it reads (as raw integers) the ANIMs our encoder writes, inside a PAK it builds, and
we read every resource of PAKs it writes. The numbers agree exactly with `retroanim dump`."""

import json

import numpy as np
import pytest
from retro_data_structures.base_resource import Dependency
from retro_data_structures.formats.anim import Anim as RdsAnim
from retro_data_structures.formats.pak import Pak as RdsPak
from retro_data_structures.formats.pak_gc import PakBody, PakFile
from retro_data_structures.game_check import Game as RdsGame

import retroanim as ra
from conftest import ANIM_SETS, CHARACTER_SETS, DATA, anim_cases, read

RDS_GAME = {"mp1": RdsGame.PRIME, "mp2": RdsGame.ECHOES}


def f32(x):
    return np.float32(x)


def field(v, bits):
    """The value of a `bits`-wide key field as rds parses it. The engine reads the stream's
    32-bit words from their lowest bit up (spec 4.5); rds's bit reader hands each field over
    with its bits in the opposite order and unsigned, so: reverse, then two's complement."""
    v = int(format(v, f"0{bits}b")[::-1], 2) if bits else 0
    return v - (1 << bits) if bits and v >= 1 << (bits - 1) else v


def wrap16(v):
    return (v + 0x8000) % 0x10000 - 0x8000


def accumulate(header, deltas):
    """The engine's 16-bit accumulators from rds's descriptor header and raw key fields."""
    acc = [wrap16(header[f"initial_{c}"]) for c in "xyz"]
    out = [list(acc)]
    for d in deltas:
        acc = [wrap16(a + field(d[c], header[f"delta_{c}"])) for a, c in zip(acc, "xyz")]
        out.append(list(acc))
    return out


def rds_numbers(data, game):
    """What retro-data-structures parses from an ANIM, in `retroanim dump`'s terms: the header,
    the keyed frames, and per channel the bone id and either the stored floats (version 0) or
    the accumulated integers and the translations and scales they make (version 2)."""
    raw = RdsAnim.parse(data, RDS_GAME[game])._raw
    a = raw.anim
    out = {"format_version": raw.anim_version, "bones": []}
    if raw.anim_version == 0:
        k = a.key_count
        c = len(a.translation_channel_index_array)
        bone_of = {}
        for bone, ch in enumerate(a.bone_channel_index_array):
            if ch < 0x80:
                bone_of.setdefault(ch, bone)
        rot_map = a.rotation_channel_index_array or list(range(c))
        scale_map = a.scale_channel_index_array or [255] * c
        scaled = sum(1 for s in scale_map if s != 255)
        out.update(
            duration=a.duration.time,
            interval=a.key_interval.time,
            root_bone_id=a.root_bone_id,
            evnt=a.event_id,
            frames=list(range(k)),
        )
        for ch in range(c):
            r, t, s = rot_map[ch], a.translation_channel_index_array[ch], scale_map[ch]
            bone = {"id": bone_of[ch]}
            bone["rotation"] = (
                [list(q) for q in a.rotation_key_array[r * k : (r + 1) * k]]
                if r != 255
                else [[1.0, 0.0, 0.0, 0.0]] * k
            )
            bone["translation"] = (
                [list(v) for v in a.translation_key_array[t * k : (t + 1) * k]]
                if t != 255
                else None
            )
            if game == "mp2":
                # Scale keys are frame-major: key f of scale track s at f·S + s.
                bone["scale"] = (
                    [list(a.scale_key_array[f * scaled + s]) for f in range(k)]
                    if s != 255
                    else None
                )
            out["bones"].append(bone)
        return out
    keyed = [key.channels for key in a.animation_keys if key.channels is not None]
    out.update(
        duration=a.duration,
        interval=a.interval,
        root_bone_id=a.root_bone_id,
        evnt=a.event_id,
        looping=a.looping_flag != 0,
        frames=[i for i, bit in enumerate(a._key_bitmap_array) if bit],
    )
    for ch, d in enumerate(a.bone_channel_descriptors):
        bone = {"id": d.bone_id}
        if d.rotation_keys_count:
            xyz = accumulate(d.rotation_keys, [k[ch].rotation.data for k in keyed])
            signs = [0] + [k[ch].rotation.wsign for k in keyed]
            bone["rotation_ints"] = [v + [s] for v, s in zip(xyz, signs)]
        else:
            bone["rotation_ints"] = None
        for what, mult in (("translation", a.translation_multiplier), ("scale", a.scale_multiplier)):
            count = d[f"{what}_keys_count"]
            if count:
                ints = accumulate(d[f"{what}_keys"], [k[ch][what] for k in keyed])
                bone[f"{what}_ints"] = ints
                # One float32 product per component, as the engine dequantises.
                bone[what] = (np.array(ints, np.float32) * f32(mult)).tolist()
            elif what == "translation" or game == "mp2":
                bone[f"{what}_ints"] = None
                bone[what] = None
        out["bones"].append(bone)
    return out


def same_floats(a, b):
    """Nested lists of numbers equal as float32 (None and shapes alike)."""
    if a is None or b is None:
        return a is b
    a, b = np.array(a, np.float32), np.array(b, np.float32)
    return a.shape == b.shape and (a.view(np.uint32) == b.view(np.uint32)).all()


def assert_agrees_with_dump(rds, dump):
    """retro-data-structures' numbers equal `retroanim dump`'s, exactly."""
    assert rds["format_version"] == dump["format_version"]
    assert f32(rds["duration"]) == f32(dump["duration"])
    assert f32(rds["interval"]) == f32(dump["interval"])
    assert rds["root_bone_id"] == dump["root_bone_id"]
    assert rds["evnt"] == dump.get("evnt")
    assert rds["frames"] == dump["frames"]
    if "looping" in rds:
        assert rds["looping"] == dump["looping"]
    assert [b["id"] for b in rds["bones"]] == [b["id"] for b in dump["bones"]]
    for r, d in zip(rds["bones"], dump["bones"]):
        for key, value in r.items():
            if key == "id":
                continue
            if key.endswith("_ints"):
                assert value == d[key], (r["id"], key)
            else:
                assert same_floats(value, d[key]), (r["id"], key)


def dump_of(cli, tmp_path, data, game, name="x.anim"):
    path = tmp_path / name
    path.write_bytes(data)
    return cli("dump", "--game", game, path).stdout


@pytest.mark.parametrize(
    "set_name,game,case",
    [pytest.param(s, g, c, id=f"{s}/{c['name']}") for s, g in ANIM_SETS for c in anim_cases(s)
     # rds cannot parse the 0-bit fields of the width-0 cases (the vectors' README says so).
     if "width0" not in c["name"]],
)
def test_rds_numbers_of_every_vector_agree_with_dump(set_name, game, case, cli):
    path = DATA / set_name / case["files"]["input"]
    dump = json.loads(cli("dump", "--game", game, path).stdout)
    assert_agrees_with_dump(rds_numbers(path.read_bytes(), game), dump)


def curves(bones, keys, seed):
    """Smooth rotations about random axes and translations, every component moving."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, keys)[None, :, None]
    axis = rng.normal(size=(bones, 1, 3))
    axis /= np.linalg.norm(axis, axis=2, keepdims=True)
    angle = (rng.uniform(0.3, 2.0, (bones, 1, 1)) * np.sin(2 * np.pi * t + rng.uniform(0, 6, (bones, 1, 1)))) + 0.2
    rot = np.concatenate([np.cos(angle / 2), axis * np.sin(angle / 2)], axis=2)
    trans = rng.uniform(-0.5, 0.5, (bones, 1, 3)) + 0.1 * np.sin(3 * t + rng.uniform(0, 6, (bones, 1, 3)))
    trans[1::2] = np.nan  # every other channel untranslated
    ids = np.arange(3, 3 + bones)
    return ra.Animation(ids, rot, trans, interval=1 / 30, looping=True, evnt=0x1234)


def our_anims():
    """ANIMs our encoder writes: re-encoded MP1 vectors and numpy curves, 0-bit components
    widened (rds cannot parse 0-bit fields)."""
    out = []
    for c in anim_cases("vectors"):
        anim = ra.Anim.from_bytes(read("vectors", c["files"]["input"]))
        data, report = ra.encode(anim, min_bits=1)
        assert report["max_rotation_error_deg"] <= 0.05
        out.append(data)
    for seed, (bones, keys) in enumerate([(6, 30), (12, 61), (20, 45)]):
        data, _ = ra.encode(curves(bones, keys, seed), min_bits=1)
        out.append(data)
        data, _ = ra.encode(curves(bones, keys, seed + 10), version=0)
        out.append(data)
    return out


def test_rds_reads_our_anims_in_a_pak_it_builds_and_we_read_it_back(cli, tmp_path):
    anims = our_anims()
    ids = [0xA1E00000 + i for i in range(len(anims))]
    body = PakBody(
        named_resources={"first_anim": Dependency("ANIM", ids[0])},
        files=[
            PakFile(i, "ANIM", should_compress=n % 2 == 0, uncompressed_data=d, compressed_data=None)
            for n, (i, d) in enumerate(zip(ids, anims))
        ],
    )
    pak_bytes = RdsPak(body, RdsGame.PRIME).build()
    dumps = {i: dump_of(cli, tmp_path, d, "mp1") for i, d in zip(ids, anims)}

    # retro-data-structures reads its archive and every ANIM in it; the numbers are ours.
    back = dict(RdsPak.parse(pak_bytes, RdsGame.PRIME).get_all_assets())
    assert sorted(back) == sorted(ids)
    for i, d in zip(ids, anims):
        res = back[i]
        assert res.type == "ANIM"
        assert res.data[: len(d)] == d and set(res.data[len(d):]) <= {0xFF}
        assert_agrees_with_dump(rds_numbers(res.data, "mp1"), json.loads(dumps[i]))

    # We read the archive retro-data-structures wrote: same resources, same dump text.
    pak = ra.Pak.from_bytes(pak_bytes)
    assert pak.game == "mp1" and len(pak) == len(anims)
    assert [r.id for r in pak] == ids
    assert [r.compressed for r in pak] == [n % 2 == 0 for n in range(len(ids))]
    assert pak.names == [("first_anim", "ANIM", ids[0])]
    assert pak.find_name("FIRST_ANIM").id == ids[0]
    decoded = pak.decode_anims()
    for i in ids:
        assert decoded[i].to_json() == dumps[i]
    assert pak.to_bytes() == pak_bytes
    assert not [f for f in ra.verify(pak_bytes) if f.is_error]


def vector_files(set_names):
    """Every well-formed file of the sets whose type a PAK holds."""
    types = {"anim": "ANIM", "cinf": "CINF", "cmdl": "CMDL", "cskr": "CSKR", "ancs": "ANCS"}
    out = []
    for s in set_names:
        for path in sorted((DATA / s).iterdir()):
            ext = path.suffix[1:]
            if ext in types and not path.name.startswith("bad_"):
                out.append((types[ext], path))
    return out


@pytest.mark.parametrize("game", ["mp1", "mp2"])
def test_we_read_every_resource_of_a_pak_rds_writes(game, cli, tmp_path):
    sets = [s for s, g in ANIM_SETS + CHARACTER_SETS if g == game]
    files = vector_files(sets)
    assert len(files) > 20
    ids = [0x10000000 + n for n in range(len(files))]
    # MP1: zlib for every other resource. MP2: rds writes an LZO piece that does not shrink as
    # a raw segment, which the engine cannot read, so only resources that shrink are
    # compressed there (as the game's packer does).
    body = PakBody(
        named_resources={p.name: Dependency(t, i) for (t, p), i in zip(files, ids)},
        files=[
            PakFile(i, t, should_compress=n % 2 == 0 and (game == "mp1" or t in ("CMDL", "ANCS")),
                    uncompressed_data=p.read_bytes(), compressed_data=None)
            for n, ((t, p), i) in enumerate(zip(files, ids))
        ],
    )
    pak_bytes = RdsPak(body, RDS_GAME[game]).build()
    pak = ra.Pak.from_bytes(pak_bytes)
    assert pak.game == game
    assert len(pak) == len(files)
    assert any(r.compressed for r in pak)
    for r, (t, path), i in zip(pak, files, ids):
        data = path.read_bytes()
        assert (r.id, r.type, r.name) == (i, t, path.name)
        got = r.data
        assert got[: len(data)] == data and set(got[len(data):]) <= {0xFF}, path.name
        parsed = r.parse()
        assert parsed.game == game
        assert parsed.to_bytes()[: len(data)] == data
        if t == "ANIM":
            assert parsed.to_json() == dump_of(cli, tmp_path, data, game, path.name)
    anims = pak.decode_anims()
    assert len(anims) == sum(1 for t, _ in files if t == "ANIM")
    listing = pak.to_dict()
    assert [r["type"] for r in listing["resources"]] == [t for t, _ in files]
