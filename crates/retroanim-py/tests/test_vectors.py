"""The package against the shared test vectors: exact decodes (engine and precise, both games),
poses, CINFs, PAK listings and character archives, byte-exact rewrites of every well-formed file,
and every malformed vector raising FormatError at the right offset."""

import json
import math
import struct

import numpy as np
import pytest

import retroanim as ra
from conftest import (
    ANIM_SETS,
    CHARACTER_SETS,
    DATA,
    anim_cases,
    cases,
    load_json,
    params,
    read,
)


def bits(values, shape):
    """float32 bit patterns of JSON numbers, so -0.0 and 0.0 differ."""
    return np.array(values, dtype=np.float32).reshape(shape).view(np.uint32)


@pytest.mark.parametrize("mode", ["engine", "precise"])
@pytest.mark.parametrize("set_name,game,case", params(ANIM_SETS, anim_cases))
def test_decode_is_exact(set_name, game, case, mode):
    expected = load_json(set_name, case["files"][mode])
    anim = ra.Anim.from_bytes(read(set_name, case["files"]["input"]), game=game)
    assert anim.game == game
    d = anim.decode(mode)
    bones = expected["bones"]
    k = len(expected["frames"])
    assert d.rotations.shape == (len(bones), k, 4)
    assert d.rotations.dtype == np.float32
    assert d.frames.tolist() == expected["frames"]
    assert d.bone_ids.tolist() == [b["id"] for b in bones]
    assert (d.duration, d.interval) == (
        np.float32(expected["duration"]),
        np.float32(expected["interval"]),
    )
    assert d.root_bone_id == expected["root_bone_id"]
    assert d.looping == expected["looping"]
    assert d.version == expected["format_version"] == anim.version
    assert d.evnt == expected.get("evnt")
    for c, b in enumerate(bones):
        assert (d.rotations[c].view(np.uint32) == bits(b["rotation"], (k, 4))).all()
        if b["translation"] is None:
            assert not d.has_translation[c]
            assert np.isnan(d.translations[c]).all()
        else:
            assert d.has_translation[c]
            assert (d.translations[c].view(np.uint32) == bits(b["translation"], (k, 3))).all()
        if b.get("scale") is None:
            assert not d.has_scale[c]
            # MP1 files (no channel has scales) have no scale array at all.
            assert (d.scales is None) == (game == "mp1" or not d.has_scale.any())
            assert d.scales is None or np.isnan(d.scales[c]).all()
        else:
            assert (d.scales[c].view(np.uint32) == bits(b["scale"], (k, 3))).all()
        if "rotation_ints" in b:
            if b["rotation_ints"] is None:
                assert not d.has_rotation[c]
            else:
                assert d.rotation_ints[c].tolist() == b["rotation_ints"]
            if b["translation_ints"] is not None:
                assert d.translation_ints[c].tolist() == b["translation_ints"]
            if b.get("scale_ints") is not None:
                assert d.scale_ints[c].tolist() == b["scale_ints"]
    # The JSON text is the vectors' form: the same document, value for value.
    assert json.loads(anim.to_json(mode)) == expected
    assert d.to_json() == anim.to_json(mode)


@pytest.mark.parametrize("set_name,game,case", params(ANIM_SETS, anim_cases))
def test_anim_header_and_rewrite(set_name, game, case):
    data = read(set_name, case["files"]["input"])
    anim = ra.Anim.from_bytes(data)  # game detected
    assert anim.game == game
    assert anim.to_bytes() == data
    assert bytes(anim) == data
    expected = load_json(set_name, case["files"]["engine"])
    assert anim.frames.tolist() == expected["frames"]
    assert anim.bone_ids == [b["id"] for b in expected["bones"]]
    assert anim.channel_count == len(expected["bones"])
    assert anim.duration == np.float32(expected["duration"])
    assert anim.interval == np.float32(expected["interval"])
    assert anim.looping == expected["looping"]
    assert anim.evnt == expected.get("evnt")
    assert anim == ra.Anim.from_bytes(data, game=game)


def pose_cases(set_name):
    return [c for c in anim_cases(set_name) if "pose" in c["files"]]


def close(got, want, tol=1e-6):
    want = np.array(want, dtype=np.float64)
    return got.shape == want.shape and np.allclose(got, want, rtol=0, atol=tol)


@pytest.mark.parametrize("set_name,game,case", params(ANIM_SETS, pose_cases))
def test_pose_matches_vectors(set_name, game, case):
    expected = load_json(set_name, case["files"]["pose"])
    anim = ra.Anim.from_bytes(read(set_name, case["files"]["input"]), game=game)
    cinf = None
    if expected["cinf"] is not None:
        cinf = ra.Cinf.from_bytes(read(set_name, expected["cinf"]), game=game)
    times = np.array(expected["times"], dtype=np.float32)
    p = ra.pose(anim, cinf, times)
    assert p.times.tolist() == times.tolist()
    samples = expected["samples"]
    ids = [b["id"] for b in samples[0]["bones"]]
    assert p.bone_ids.tolist() == ids
    if cinf is not None:
        assert ids == cinf.pose_order
    for t, s in enumerate(samples):
        assert s["time"] == np.float32(times[t])
        for j, b in enumerate(s["bones"]):
            assert close(p.rotations[t, j], b["rotation"])
            if b["translation"] is None:
                assert np.isnan(p.translations[t, j]).all()
            else:
                assert close(p.translations[t, j], b["translation"])
            if b.get("scale") is not None:
                assert close(p.scales[t, j], b["scale"])
            if cinf is None:
                assert "model_rotation" not in b
                continue
            assert close(p.model_rotations[t, j], b["model_rotation"])
            assert close(p.model_translations[t, j], b["model_translation"])
            if "model_scale" in b:
                assert close(p.model_scales[t, j], b["model_scale"])
                assert close(p.model_translations_scaled[t, j], b["model_translation_scaled"])
    if cinf is None:
        assert p.model_rotations is None and p.model_translations is None


def test_pose_accepts_decoded_arrays_and_scalars():
    anim = ra.Anim.from_bytes(read("vectors", "v2_spec_example.anim"))
    cinf = ra.Cinf.from_bytes(read("vectors", "v2_spec_example.cinf"))
    a = ra.pose(anim, cinf, [0.0, 0.05])
    b = ra.pose(anim.decode(), cinf, np.array([0.0, 0.05]))
    assert (a.model_translations == b.model_translations).all()
    one = ra.pose(anim, cinf, 0.05)
    assert (one.model_translations[0] == a.model_translations[1]).all()
    every = ra.pose(anim, cinf)  # every frame slot
    assert every.times.tolist() == anim.decode().frame_times().tolist()
    assert len(every.times) == 4


def cinf_cases(set_name):
    return cases(set_name, "cinf")


@pytest.mark.parametrize("set_name,game,case", params(ANIM_SETS, cinf_cases))
def test_cinf_matches_vectors(set_name, game, case):
    data = read(set_name, case["files"]["input"])
    expected = load_json(set_name, case["files"]["expected"])
    cinf = ra.Cinf.from_bytes(data)
    assert cinf.game == game
    assert cinf.to_bytes() == data
    assert cinf.to_dict() == expected
    assert len(cinf) == len(cinf.bones) == len(cinf.bone_ids)
    names = {n["name"]: n["bone_id"] for n in expected.get("names", [])} if "names" in expected else None
    if names is not None:
        assert cinf.names == names
    for b in cinf.bones:
        assert cinf.parent_of(b.id) in (None, b.parent_id)
        assert b.name == cinf.name_of(b.id)
    assert cinf.origins.shape == (len(cinf), 3)
    assert [tuple(o) for o in cinf.origins.tolist()] == [b.origin for b in cinf.bones]


def test_cinf_fields_of_a_named_skeleton():
    cinf = ra.Cinf.from_bytes(read("vectors", "v2_spec_example.cinf"))
    assert cinf.bone_ids == [3, 4, 5]
    assert cinf.names == {"Character": 3, "arm": 4, "hand": 5}
    assert [(b.id, b.parent_id, b.origin) for b in cinf.bones] == [
        (3, 2, (0.0, 0.0, 0.0)),
        (4, 3, (0.0, 0.5, 0.0)),
        (5, 4, (0.25, 0.5, 0.0)),
    ]
    assert cinf.rest_offset(5) == (0.25, 0.0, 0.0)
    assert cinf.parent_of(3) is None and cinf.parent_of(5) == 4
    assert cinf.pose_order == cinf.build_order == [3, 4, 5]
    assert cinf.validate() == []


def character_cases(set_name):
    return [c for c in cases(set_name) if "input" in c["files"] and c["kind"] != "malformed"]


CLASSES = {"cmdl": ra.Cmdl, "cskr": ra.Cskr, "ancs": ra.Ancs, "pak": ra.Pak}


@pytest.mark.parametrize("set_name,game,case", params(CHARACTER_SETS, character_cases))
def test_container_vectors(set_name, game, case):
    data = read(set_name, case["files"]["input"])
    expected = load_json(set_name, case["files"]["expected"])
    cls = CLASSES[case["kind"]]
    f = cls.from_bytes(data)
    assert f.game == game
    assert f.to_bytes() == data
    assert type(ra.parse(data)) is cls
    got = f.to_dict()
    if cls is ra.Pak:
        # The listing is the vector's header, names and resources members.
        for key in ("header", "names", "resources"):
            assert got[key] == expected[key]
        assert len(f) == len(expected["resources"])
        assert [r.id for r in f] == [r["id"] for r in expected["resources"]]
        assert [r.type for r in f.resources] == [r["type"] for r in expected["resources"]]
        assert f.names == [(n["name"], n["type"], n["id"]) for n in expected["names"]]
    else:
        assert got == expected


@pytest.mark.parametrize("set_name,game", CHARACTER_SETS)
def test_character_archive_contents(set_name, game):
    pak = ra.Pak.from_bytes(read(set_name, "characters.pak"))
    expected = load_json(set_name, "characters.pak.json")
    # Every file the archive was built from comes back, inflated on demand.
    for f in expected["files"]:
        r = pak.find(f["id"], f["type"])
        assert r is not None and r.type == f["type"]
        data = read(set_name, f["file"])
        got = r.data
        assert got[: len(data)] == data and set(got[len(data):]) <= {0xFF}
        parsed = r.parse()
        assert parsed.to_bytes()[: len(data)] == data
    anims = pak.decode_anims()
    assert sorted(anims) == sorted(a["id"] for a in expected["anims"])
    for a in expected["anims"]:
        d = anims[a["id"]]
        assert (d.version, d.duration) == (a["format_version"], np.float32(a["duration"]))
        stored = ra.Anim.from_bytes(read(set_name, a["file"]), game=game).decode()
        assert d.to_json() == stored.to_json()
    ancs = pak.find(expected["files"][0]["id"], "ANCS").parse()
    chars = ancs.characters
    assert [c.name for c in chars] == [c["name"] for c in expected["characters"]]
    for c, e in zip(chars, expected["characters"]):
        assert (c.cinf, c.cmdl, c.cskr) == (e["skeleton"], e["model"], e["skin"])
        assert [(a.name, a.anim_ids) for a in c.animations] == [
            (x["name"], x["anim_ids"]) for x in e["animations"]
        ]


# ---------------------------------------------------------------------------------------------
# Malformed vectors: FormatError at the offset the bytes themselves point to.


def u32(b, at):
    return struct.unpack_from(">I", b, at)[0]


def first_diff(a, b):
    return next(i for i, (x, y) in enumerate(zip(a, b)) if x != y)


def pak_entry_of_block_past_end(b):
    """The table-entry offset of the first resource whose block runs past the end (MP1 layout,
    CONTAINERS §1: header 8 bytes, names, resource count, 20-byte entries)."""
    at = 12
    for _ in range(u32(b, 8)):
        at += 12 + u32(b, at + 8)
    table = at + 4
    for i in range(u32(b, at)):
        e = table + 20 * i
        if u32(b, e + 16) + u32(b, e + 12) > len(b):
            return e
    raise AssertionError("no block runs past the end")


def cmdl_section_entry_past_end(b):
    """The section-size entry of the first section that runs past the end (§CMDL: count at
    0x24, sizes from 0x2C, data from ROUND_UP_32(0x2C + 4·count))."""
    n = u32(b, 0x24)
    at = (0x2C + 4 * n + 31) // 32 * 32
    for i in range(n):
        at += u32(b, 0x2C + 4 * i)
        if at > len(b):
            return 0x2C + 4 * i
    raise AssertionError("no section runs past the end")


def expected_error(set_name, name, b):
    """(kind, offset) each malformed vector must raise, derived from its bytes."""
    good = lambda f: read(set_name, f)  # noqa: E731
    if set_name == "vectors":
        return {
            # The version word of an empty file.
            "bad_empty": lambda: ("eof", 0),
            "bad_version1": lambda: ("version", 0),
            # v0: the channel count follows the 100-byte bone map at 0x20.
            "bad_v0_huge_channels": lambda: ("count", 0x20 + 100),
            # The rotation key count follows the translation map (channel count C at 0x84, then
            # C map bytes); the file ends inside the keys it counts.
            "bad_v0_truncated": lambda: ("count", 0x88 + u32(b, 0x84)),
            # The vector's text says bone 4's z width was raised, but the changed byte is its
            # translation key count (0 → 30, at descriptor 2 + 16), so a translation block is
            # read and the file ends at its last field: the end of the file.
            "bad_v2_short_bitstream": lambda: ("eof", len(b)),
        }[name]()
    if set_name == "vectors-echoes":
        spec = next(c for c in cases(set_name) if c["name"] == "v2_spec_example")["info"]
        words = math.ceil(spec["bits_per_key"] * spec["keys"] / 32)
        return {
            "bad_version1": lambda: ("version", 0),
            # The worked example cut inside its bitstream: the stream starts 4·W bytes before
            # the example's end.
            "bad_v2_truncated": lambda: ("eof", spec["bytes"] - spec["trailing_ff"] - 4 * words),
            # Seven descriptors where three are stored: they run to the end of the file.
            "bad_v2_descriptors_past_end": lambda: ("eof", len(b)),
            "bad_v2_huge_channels": lambda: ("count", b.index(b"\xff\xff\xff\xff")),
            # MP2 v0: three channel maps (u32 C + C bytes each) after the bone map, then the
            # scale key count.
            "bad_v0_huge_scale_count": lambda: ("count", 0x84 + 3 * (4 + u32(b, 0x84))),
        }[name]()
    if set_name == "vectors-character":
        return {
            # The meta-animation kind is a u32 whose last byte was changed.
            "bad_ancs_meta_kind": lambda: ("value", first_diff(b, good("characters.ancs")) - 3),
            # Cut between two fields: the next one starts at the end.
            "bad_ancs_truncated": lambda: ("eof", len(b)),
            # The display-list size word whose last byte was changed.
            "bad_cmdl_dl_past_section": lambda: ("inconsistent", first_diff(b, good("humanoid.cmdl")) - 3),
            "bad_cmdl_index_range": lambda: ("value", first_diff(b, good("humanoid.cmdl"))),
            "bad_cmdl_truncated": lambda: ("inconsistent", cmdl_section_entry_past_end(b)),
            "bad_cskr_huge_rules": lambda: ("count", 0),
            # 54 bytes cannot hold the 9 rules the count at 0 promises.
            "bad_cskr_truncated": lambda: ("count", 0),
            "bad_pak_huge_count": lambda: ("count", b.index(b"\x0f\xff\xff\xff")),
            # The offset field (+16) of the entry whose block runs past the end.
            "bad_pak_truncated": lambda: ("value", pak_entry_of_block_past_end(b) + 16),
        }[name]()
    good_pak = good("pak_lzo.pak")
    d = first_diff(b, good_pak) if len(b) == len(good_pak) else -1
    return {
        "bad_cmdl_index_range": lambda: ("value", first_diff(b, good("warden.cmdl"))),
        "bad_cskr_huge_table": lambda: ("count", b.index(b"\x7f\xff\xff\xff")),
        # The segment length (a u16 ending at the changed byte) is shorter than the stream: it
        # ends inside an instruction, at the length field's end + the length.
        "bad_pak_lzo_truncated": lambda: ("value", d + 1 + struct.unpack_from(">H", b, d - 1)[0]),
        "bad_pak_raw_segment": lambda: ("value", d),
        "bad_pak_segment_past_block": lambda: ("inconsistent", d),
        # The decompressed-size prefix (a u32 at the block's start) whose last byte changed.
        "bad_pak_size_mismatch": lambda: ("inconsistent", d - 3),
    }[name]()


def malformed(set_name):
    return cases(set_name, "malformed")


CLASS_OF = {
    "anim": ra.Anim,
    "cinf": ra.Cinf,
    "cmdl": ra.Cmdl,
    "cskr": ra.Cskr,
    "ancs": ra.Ancs,
    "pak": ra.Pak,
}


@pytest.mark.parametrize(
    "set_name,game,case", params(ANIM_SETS + CHARACTER_SETS, malformed)
)
def test_malformed_vectors_raise_format_error_at_the_offset(set_name, game, case):
    file = case["files"]["input"]
    b = read(set_name, file)
    assert load_json(set_name, case["files"]["expect"])["outcome"] == "error"
    cls = CLASS_OF[file.rsplit(".", 1)[1]]
    with pytest.raises(ra.FormatError) as info:
        f = cls.from_bytes(b, game=game)
        # Containers whose tables read cleanly fail where a resource is read.
        if cls is ra.Anim:
            f.decode()
        elif cls is ra.Pak:
            for r in f:
                r.data
    e = info.value
    assert isinstance(e, ValueError)
    kind, offset = expected_error(set_name, case["name"], b)
    assert (e.kind, e.offset) == (kind, offset), str(e)
    assert e.field and f"0x{offset:X}" in str(e)
    if case.get("severity") == "absurd-count":
        assert e.kind == "count"
    # verify() reports the same problem as a finding instead of raising.
    findings = ra.verify(b, game=game)
    assert any(f.is_error for f in findings)


def test_wrong_format_names_what_the_bytes_are():
    cinf = read("vectors", "v2_spec_example.cinf")
    with pytest.raises(ra.FormatError) as info:
        ra.Anim.from_bytes(cinf)
    assert info.value.found_format == "CINF"
    assert "CINF skeleton, not an ANIM" in str(info.value)
    e = ra.FormatError("by hand")
    assert (e.field, e.offset, e.kind) == (None, None, None)


def test_every_vector_rewrites_byte_for_byte():
    seen = 0
    for path in sorted(DATA.glob("vectors*/*")):
        ext = path.suffix[1:]
        if ext not in CLASS_OF or path.name.startswith("bad_"):
            continue
        data = path.read_bytes()
        # The game is given: the MP2 character set's CINFs (root parent 0xFFFFFFFF, not 97) do
        # not validate, so detection cannot tell their game.
        game = "mp2" if "echoes" in path.parent.name else "mp1"
        f = ra.parse(data, format=ext, game=game)
        assert type(f) is CLASS_OF[ext], path
        assert f.to_bytes() == data, path
        seen += 1
    assert seen >= 60
