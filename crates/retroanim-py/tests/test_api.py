"""The package as a script uses it, and against the CLI: every text the CLI prints for a file
(`dump`, `info`, `pak list --json`, `pose`, `verify -w`, `encode --json`) is what the package
returns; encode round trips stay within their budgets; archives are built, edited and decoded;
bad arguments and unsupported requests raise clear errors."""

import concurrent.futures
import json
import struct

import numpy as np
import pytest

import retroanim as ra
from conftest import ANIM_SETS, CHARACTER_SETS, DATA, anim_cases, read
from test_rds_interop import curves

ALL_FILES = sorted(
    p
    for s, _ in ANIM_SETS + CHARACTER_SETS
    for p in (DATA / s).iterdir()
    if p.suffix[1:] in ("anim", "cinf", "cmdl", "cskr", "ancs", "pak") and not p.name.startswith("bad_")
)


def game_of(path):
    return "mp2" if "echoes" in path.parent.name else "mp1"


@pytest.mark.parametrize("path", ALL_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_dump_and_info_are_the_clis_text(path, cli):
    data, game, fmt = path.read_bytes(), game_of(path), path.suffix[1:]
    # The format is given as the CLI takes it from the extension.
    assert ra.dump(data, format=fmt, game=game) == cli("dump", "--game", game, path).stdout
    text = cli("info", "--game", game, path).stdout
    assert ra.summary(data, name=str(path), format=fmt, game=game) == text
    if path.suffix == ".anim":
        precise = cli("dump", "--decode", "precise", "--game", game, path).stdout
        assert ra.Anim.from_bytes(data, game=game).to_json("precise") == precise
    if path.suffix == ".pak":
        listing = cli("pak", "list", "--json", "--game", game, path).stdout
        assert ra.Pak.from_bytes(data, game=game).to_json() == listing
    lines = cli("verify", "-w", "--game", game, path, check=False).stdout.splitlines()
    findings = ra.verify(data, format=fmt, game=game)
    ours = [f"{path}: {f}" for f in findings]
    errors = any(f.is_error for f in findings)
    assert lines == ours + ([] if errors else [f"{path}: ok"])


def test_pose_json_is_the_clis(cli):
    anim, cinf = DATA / "vectors" / "v2_mf_smooth.anim", DATA / "vectors" / "v2_mf_smooth.cinf"
    times = [0.0, 0.1, 0.25, 0.5, 0.9]
    for mode in ("engine", "baked"):
        out = cli("pose", anim, "--skeleton", cinf, "--mode", mode, *[f"--time={t}" for t in times])
        want = json.loads(out.stdout)
        p = ra.pose(
            ra.Anim.from_bytes(anim.read_bytes()),
            ra.Cinf.from_bytes(cinf.read_bytes()),
            times,
            mode=mode,
        )
        got = json.loads(p.to_json())
        assert want.pop("cinf") == cinf.name and got.pop("cinf") is None
        assert got == want


def quat_angle_deg(a, b):
    """Angle between rotations (sign-blind), in double: 4·atan2(|a − b|, |a + b|) of the unit
    quaternions, which stays accurate for nearly equal keys where acos of a dot would not."""
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    b = np.where((a * b).sum(-1, keepdims=True) < 0, -b, b)
    return np.degrees(4 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1)))


def measured_errors(original, data, norm="euclidean"):
    """Largest rotation (degrees) and translation error (in ``norm``) of the encoded file,
    sampled as the engine samples it at every original key's time, against the original keys."""
    encoded = ra.Anim.from_bytes(data)
    times = (original.frames * np.float32(original.interval)).astype(np.float32)
    p = ra.pose(encoded, None, times)
    col = {b: j for j, b in enumerate(p.bone_ids.tolist())}
    rot = tr = 0.0
    for c, bone in enumerate(original.bone_ids.tolist()):
        j = col[bone]
        rot = max(rot, quat_angle_deg(original.rotations[c], p.rotations[:, j]).max())
        if original.has_translation[c]:
            diff = original.translations[c].astype(np.float64) - p.translations[:, j]
            d = np.linalg.norm(diff, axis=-1) if norm == "euclidean" else np.abs(diff).max(axis=-1)
            tr = max(tr, d.max())
    return rot, tr


ENCODABLE = anim_cases("vectors")


def encodable():
    """Every MP1 vector at the CLI's default budget; smooth curves also at tighter ones."""
    out = [pytest.param(c["name"], (0.05, 0.0005), id=c["name"]) for c in ENCODABLE]
    for budget in [(0.05, 0.0005), (0.03, 0.0003), (0.1, 0.001)]:
        out.append(pytest.param("curves", budget, id=f"curves-{budget[0]}"))
    return out


def test_pose_warns_of_bones_the_skeleton_lacks():
    walk = ra.Anim.from_bytes(read("vectors", "v2_mf_smooth.anim"))
    small = ra.Cinf.from_bytes(read("vectors", "v2_spec_example.cinf"))
    with pytest.warns(UserWarning) as caught:
        p = ra.pose(walk, small, 0.0)
    assert [str(w.message).split(" is animated")[0] for w in caught] == [f"bone {b}" for b in range(6, 11)]
    assert list(p.bone_ids) == [3, 4, 5]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ra.pose(walk, ra.Cinf.from_bytes(read("vectors", "v2_mf_smooth.cinf")), 0.0)


@pytest.mark.parametrize("name,budget", encodable())
def test_encode_round_trips_within_budget(name, budget):
    if name == "curves":
        anim = curves(16, 50, seed=11)
        original = anim
    else:
        anim = ra.Anim.from_bytes(read("vectors", f"{name}.anim"))
        original = anim.decode()
    rot_budget, tr_budget = budget
    data, report = ra.encode(anim, max_rotation_error=rot_budget, max_translation_error=tr_budget)
    assert report["bytes"] == len(data)
    assert report["max_rotation_error_deg"] <= rot_budget
    assert report["max_translation_error"] <= tr_budget
    assert report["frames_total"] == original.key_count
    rot, tr = measured_errors(original, data)
    # Measured here in double from the float32 samples: within the budget up to float32 rounding.
    assert rot <= rot_budget + 1e-4
    assert tr <= tr_budget + 1e-6
    assert abs(rot - report["max_rotation_error_deg"]) < 1e-3
    widened, _ = ra.encode(anim, max_rotation_error=rot_budget, max_translation_error=tr_budget, min_bits=1)
    narrow = ra.Anim.from_bytes(data).decode().to_json()
    assert ra.Anim.from_bytes(widened).decode().to_json() == narrow


def test_encode_from_curves_dicts_and_text_agree(cli, tmp_path):
    a = curves(10, 40, seed=7)
    data, report = ra.encode(a)
    rot, tr = measured_errors(a, data)
    assert rot <= 0.05 + 1e-4 and tr <= 0.0005 + 1e-6
    back = ra.Anim.from_bytes(data)
    assert back.looping is True and back.evnt == 0x1234 and back.bone_ids == list(range(3, 13))
    assert back.decode().has_translation.tolist() == [c % 2 == 0 for c in range(10)]
    # The dump-form dict and text give the same file; so does the CLI's encode of that text.
    text = a.to_json()
    assert ra.encode(json.loads(text))[0] == data
    assert ra.encode(text)[0] == data
    src = tmp_path / "curves.json"
    src.write_text(text)
    out = tmp_path / "curves.anim"
    r = cli("encode", src, "-o", out, "--json")
    assert out.read_bytes() == data
    cli_report = json.loads(r.stdout)
    assert cli_report.pop("output") == str(out)
    assert cli_report == report


def test_encode_measures_translations_per_component_when_asked(cli, tmp_path):
    a = curves(10, 40, seed=5)
    budget = 0.002
    data, report = ra.encode(a, max_translation_error=budget, vector_norm="component")
    assert report["vector_norm"] == "component"
    assert report["max_translation_error"] <= budget
    _, tr = measured_errors(a, data, norm="component")
    assert tr <= budget + 1e-6
    # Each component gets the whole budget instead of budget/√3: no larger a file here.
    euclidean, e_report = ra.encode(a, max_translation_error=budget)
    assert e_report["vector_norm"] == "euclidean"
    assert len(data) <= len(euclidean)
    src = tmp_path / "curves.json"
    src.write_text(a.to_json())
    out = tmp_path / "curves.anim"
    r = cli("encode", src, "-o", out, "--max-translation-error", str(budget), "--vector-norm", "component", "--json")
    assert out.read_bytes() == data
    cli_report = json.loads(r.stdout)
    assert cli_report.pop("output") == str(out)
    assert cli_report == report
    with pytest.raises(ValueError, match="vector_norm"):
        ra.encode(a, vector_norm="manhattan")


def test_encode_version0_keeps_the_floats():
    a = curves(5, 12, seed=3)
    data, report = ra.encode(a, version=0)
    back = ra.Anim.from_bytes(data)
    assert back.version == 0
    d = back.decode()
    # The encoder stores the prepared (unit, hemisphere-continuous) keys.
    assert (quat_angle_deg(a.rotations, d.rotations) < 1e-4).all()
    assert report["max_rotation_error_deg"] < 1e-4


def test_encode_bounds_model_space_positions():
    anim = ra.Anim.from_bytes(read("vectors", "v2_mf_smooth.anim"))
    cinf = ra.Cinf.from_bytes(read("vectors", "v2_mf_smooth.cinf"))
    data, report = ra.encode(anim, skeleton=cinf, max_position_error=0.001)
    assert report["max_model_position_error"] <= 0.001
    original = anim.decode()
    times = (original.frames * np.float32(original.interval)).astype(np.float32)
    for mode in ("engine", "baked"):
        want = ra.pose(original, cinf, times, mode=mode).model_translations
        got = ra.pose(ra.Anim.from_bytes(data), cinf, times, mode=mode).model_translations
        assert np.linalg.norm(want.astype(np.float64) - got, axis=-1).max() <= 0.001 + 1e-6
    with pytest.raises(ValueError, match="skeleton"):
        ra.encode(anim, max_position_error=0.001)


@pytest.mark.parametrize("version", [2, 0])
def test_encode_writes_echoes_files_with_their_scale(cli, tmp_path, version):
    src = DATA / "vectors-echoes" / "v2_scale.anim"
    anim = ra.Anim.from_bytes(src.read_bytes())
    assert anim.game == "mp2"
    data, report = ra.encode(anim, version=version, max_scale_error=0.0002)
    back = ra.Anim.from_bytes(data)
    assert back.game == "mp2" and back.version == version
    # The CLI's recompress writes the same file.
    out = tmp_path / "out.anim"
    cli("recompress", "--game", "mp2", "--version", str(version), "--max-scale-error", "0.0002", src, "-o", out)
    assert out.read_bytes() == data
    # Sampled as the engine samples the new file at every original key's time.
    original = anim.decode()
    times = (original.frames * np.float32(original.interval)).astype(np.float32)
    p = ra.pose(back, None, times)
    col = {b: j for j, b in enumerate(p.bone_ids.tolist())}
    scaled = 0
    for c, bone in enumerate(original.bone_ids.tolist()):
        if original.has_scale[c]:
            got = p.scales[:, col[bone]].astype(np.float64)
            assert np.linalg.norm(original.scales[c] - got, axis=-1).max() <= 0.0002 + 1e-6
            scaled += 1
    assert scaled > 0
    assert report["bytes"] == len(data)


def test_encode_rejects_what_it_cannot_do():
    smooth = ra.Anim.from_bytes(read("vectors", "v2_mf_smooth.anim"))
    # Below what the format can store for this clip: refused, with the floor named.
    with pytest.raises(ValueError, match="budget"):
        ra.encode(smooth, max_rotation_error=0.001)
    with pytest.raises(ValueError, match="version"):
        ra.encode(smooth, version=1)
    with pytest.raises(ValueError, match="translation error budget is inf"):
        ra.encode(smooth, max_translation_error=float("inf"))
    with pytest.raises(ra.FormatError) as info:
        ra.encode('{"duration": 1.0')
    assert info.value.kind == "json"


def test_animation_arrays_are_the_data():
    anim = ra.Anim.from_bytes(read("vectors", "v2_spec_example.anim"))
    d = anim.decode()
    assert d.decode_mode == "engine" and d.to_json() == anim.to_json()
    assert d.to_dict() == json.loads(anim.to_json())
    # Changing an array in place changes what the animation is.
    d.translations[0, 1] = [1.0, 2.0, 3.0]
    assert d.to_dict()["bones"][0]["translation"][1] == [1.0, 2.0, 3.0]
    built = ra.Animation(
        [3, 4],
        d.rotations,
        d.translations,
        interval=d.interval,
        frames=d.frames,
        duration=d.duration,
        looping=True,
    )
    assert built.to_json() == d.to_json(with_ints=False)
    assert built.has_translation.tolist() == [True, False]
    assert built.rotation_ints is None and built.decode_mode is None
    assert ra.Animation.from_json(d.to_json()).to_json() == d.to_json(with_ints=False)
    assert d.frame_times().tolist() == [np.float32(i * np.float32(d.interval)) for i in range(4)]
    with pytest.raises(ValueError, match="shape"):
        ra.Animation([3], d.rotations, interval=0.1)
    with pytest.raises(ValueError, match="shape"):
        ra.Animation([3, 4], d.rotations, np.zeros((2, 2, 3)), interval=0.1)
    with pytest.raises(ValueError, match="game"):
        ra.Animation([3, 4], d.rotations, interval=0.1, game="mp3")


def test_mp2_decode_has_scale_and_rotationless_channels():
    d = ra.Anim.from_bytes(read("vectors-echoes", "v2_rotless.anim")).decode()
    assert d.game == "mp2" and d.evnt is None
    assert d.has_rotation.tolist() == [True, True, False, True, False, False]
    assert (d.rotations[2] == [1, 0, 0, 0]).all()
    assert d.has_scale.tolist() == [False, True, False, False, True, False]
    assert np.isnan(d.scales[0]).all() and not np.isnan(d.scales[1]).any()


def test_archives_build_edit_and_decode():
    walk = read("vectors", "v2_mf_smooth.anim")
    cinf = read("vectors", "v2_mf_smooth.cinf")
    pak = ra.Pak.build(
        [("ANIM", 1, walk, "zlib"), ("CINF", 2, cinf), ("ANIM", 3, walk[:60], "zlib")],
        names=[("walk", "ANIM", 1)],
    )
    assert len(pak) == 3 and 2 in pak and 4 not in pak
    assert [r.compressed for r in pak] == [True, False, True]
    assert pak[0].data == walk and pak[-1].data == walk[:60]
    with pytest.raises(IndexError):
        pak[3]
    assert pak.find(2).type == "CINF" and pak.find(2, "ANIM") is None
    with pytest.raises(ValueError, match="not four characters"):
        pak.find(2, "ANI")
    assert pak.find_name("WALK").id == 1 and pak[0].name == "walk"
    assert isinstance(pak.find(2).parse(), ra.Cinf)
    with pytest.raises(ra.FormatError, match="ANIM 0x00000003"):
        pak.decode_anims()
    anims = pak.decode_anims(errors="skip")
    assert list(anims) == [1]
    assert anims[1].to_json() == ra.Anim.from_bytes(walk).to_json()
    # Replacing makes a new archive; the old one is unchanged.
    spec = read("vectors", "v2_spec_example.anim")
    new = pak.replace(3, spec)
    assert new.find(3).data == spec and pak.find(3).data == walk[:60]
    assert set(new.decode_anims()) == {1, 3}
    with pytest.raises(ra.FormatError):
        pak.replace(1, cinf)  # not an ANIM
    with pytest.raises(ValueError, match="no resource"):
        pak.replace(99, spec)
    again = ra.Pak.from_bytes(new.to_bytes())
    assert again == new and again.to_bytes() == new.to_bytes()
    with pytest.raises(ValueError, match="four characters"):
        ra.Pak.build([("AN", 1, walk)])
    with pytest.raises(ValueError, match="MP2|LZO|zlib"):
        ra.Pak.build([("ANIM", 1, walk, "lzo")])


def test_stats_are_the_clis_and_name_what_they_could_not_read(cli, tmp_path):
    walk = read("vectors", "v2_mf_smooth.anim")
    broken = ra.Pak.build([("ANIM", 1, walk, "zlib"), ("ANIM", 3, walk[:60], "zlib")])
    (tmp_path / "broken.pak").write_bytes(broken.to_bytes())
    paths = [
        DATA / "vectors-character" / "characters.pak",
        DATA / "vectors-echoes-character" / "characters.pak",
        DATA / "vectors" / "v2_spec_example.anim",
        DATA / "vectors-echoes" / "v2_basic.anim",
        DATA / "vectors" / "bad_v0_truncated.anim",
        DATA / "vectors" / "cinf_named.cinf",
        tmp_path / "broken.pak",
    ]
    st = ra.stats([p.read_bytes() for p in paths])
    r = cli("stats", "--json", "-q", *paths, check=False)
    assert r.returncode == 1
    assert st.to_json() == r.stdout and st.to_dict() == json.loads(r.stdout)
    assert str(st) == cli("stats", "-q", *paths, check=False).stdout
    assert [f[:2] for f in st.failures] == [(4, None), (5, None), (6, 3)]
    # The CLI names the same failures, each under its file (and ANIM id).
    labels = [f"{paths[i]}: " + (f"ANIM 0x{rid:08X}: " if rid is not None else "") for i, rid, _ in st.failures]
    assert r.stderr.splitlines() == [f"retroanim: {lab}{msg}" for lab, (_, _, msg) in zip(labels, st.failures)]
    in_paks = sum(r.type == "ANIM" for p in paths[:2] for r in ra.Pak.from_bytes(p.read_bytes()))
    d = st.to_dict()
    assert (d["anims"], d["unreadable"]) == (in_paks + 2 + 1, 3)
    assert "1 failures" in repr(ra.stats([read("vectors", "cinf_named.cinf")]))
    with pytest.raises(ValueError, match="game"):
        ra.stats([walk], game="mp3")


def test_disc_images_list_read_and_open_their_paks(cli, tmp_path):
    from gamecube_iso import gamecube_iso

    mp1 = read("vectors-character", "characters.pak")
    small = read("vectors-character", "pak_spec_minimal.pak")
    files = [("opening.bnr", b"banner"), ("Metroid1.pak", mp1), ("Worlds/Small.pak", small)]
    iso = gamecube_iso("GM8E01", "Metroid Prime", files)
    path = tmp_path / "prime.iso"
    path.write_bytes(iso)
    for disc in (ra.Disc.open(path), ra.Disc.open(str(path)), ra.Disc.from_bytes(iso)):
        assert (disc.game_id, disc.title, disc.game, disc.format) == ("GM8E01", "Metroid Prime", "mp1", "ISO")
        assert disc.size == len(iso)
        assert disc.files == ["opening.bnr", "Metroid1.pak", "Worlds/Small.pak"]
        assert disc.paks == ["Metroid1.pak", "Worlds/Small.pak"]
        assert disc.read("opening.bnr") == b"banner" and disc.read("/worlds/small.PAK") == small
        assert "small.pak" in disc and "nothing.pak" not in disc
        assert disc.pak("Metroid1.pak") == ra.Pak.from_bytes(mp1, game="mp1")
        assert disc.to_json() == cli("info", "--json", path).stdout
        assert "GM8E01" in repr(disc) and "2 PAKs" in repr(disc)
    # The statistics of its PAKs are the CLI's over the disc.
    d = ra.Disc.open(path)
    st = ra.stats([d.read(p) for p in d.paks])
    assert st.to_json() == cli("stats", "--json", "-q", path).stdout
    # An Echoes disc: its archives are read as Echoes archives (LZO).
    mp2 = read("vectors-echoes-character", "characters.pak")
    echoes = ra.Disc.from_bytes(gamecube_iso("G2ME01", "Metroid Prime 2 Echoes", [("Metroid2.pak", mp2)]))
    assert echoes.game == "mp2" and echoes.pak("metroid2.pak") == ra.Pak.from_bytes(mp2, game="mp2")
    assert echoes.pak("Metroid2.pak", game="mp2").game == "mp2"
    with pytest.raises(ValueError, match="game"):
        echoes.pak("Metroid2.pak", game="mp4")
    with pytest.raises(KeyError, match="Metroid1.pak"):
        d.read("Metroid4.pak")
    with pytest.raises(FileNotFoundError):
        ra.Disc.open(tmp_path / "missing.iso")
    with pytest.raises(ra.FormatError, match="cannot open as a disc image") as e:
        ra.Disc.from_bytes(b"\0" * 0x8000)
    assert e.value.kind == "disc"
    broken = bytearray(iso)
    struct.pack_into(">I", broken, 0x428, 0x7FFF_FFFF)  # an FST larger than the console's memory
    with pytest.raises(ra.FormatError, match="FST size") as e:
        ra.Disc.from_bytes(bytes(broken))
    assert (e.value.field, e.value.offset) == ("FST size", 0x428)


@pytest.mark.parametrize("set_name", ["vectors-character", "vectors-echoes-character"])
def test_extract_characters_is_the_clis(cli, tmp_path, set_name):
    path = DATA / set_name / "characters.pak"
    pak = ra.Pak.from_bytes(path.read_bytes())
    for in_place in (False, True):
        out = tmp_path / f"out-{in_place}"
        cli("extract", "-q", "-o", out, path, *(["--in-place"] if in_place else []))
        got = ra.extract_characters([pak], in_place=in_place)
        written = {p.name: p.read_bytes() for p in out.iterdir() if p.suffix == ".glb"}
        assert got.files == written and len(written) > 0
        assert got.index_json == (out / "index.json").read_text()
        assert got.index() == json.loads(got.index_json)
        assert got.failures == got.index()["failures"] and got.warnings == got.index()["warnings"]
    assert f"{len(got.files)} characters" in repr(got)
    got = ra.extract_characters([pak])
    # Without the skeleton a character cannot be exported: it is named, the others still made.
    cinf = next(r for r in pak if r.type == "CINF")
    broken = pak.replace(cinf.id, b"not a skeleton", "stored")
    partial = ra.extract_characters([broken])
    assert partial.failures and len(partial.files) < len(got.files)
    # An archive given first wins for the resources it has: the good skeleton before the
    # broken one (the second archive's characters come again, as NAME_2).
    both = ra.extract_characters([pak, broken])
    assert {n: both.files[n] for n in got.files} == got.files
    assert ra.extract_characters([]).files == {}


def test_long_batch_calls_report_progress_and_raise_what_it_raises():
    pak = ra.Pak.from_bytes(read("vectors-character", "characters.pak"))
    anims = sum(r.type == "ANIM" for r in pak)
    for call, total in (
        (lambda p: pak.decode_anims(progress=p), anims),
        (lambda p: ra.extract_characters([pak], progress=p), 2),
    ):
        seen = []
        call(lambda done, n: seen.append((done, n)))
        # Called once per item, from whichever thread finished it, counting up to the total.
        assert sorted(seen) == [(i, total) for i in range(1, total + 1)]

        def stop(done, n):
            raise KeyError("stop here")

        with pytest.raises(KeyError, match="stop here"):
            call(stop)


def test_gltf_export_and_import_match_the_cli(cli, tmp_path):
    anim_path, cinf_path = DATA / "vectors" / "v2_mf_smooth.anim", DATA / "vectors" / "v2_mf_smooth.cinf"
    anim = ra.Anim.from_bytes(anim_path.read_bytes())
    cinf = ra.Cinf.from_bytes(cinf_path.read_bytes())
    # Root motion kept (the default): bone 3 is a channel too, so the whole animation comes back.
    glb = ra.export_gltf([anim], cinf, names=["smooth"])
    assert glb[:4] == b"glTF" and struct.unpack_from("<I", glb, 8)[0] == len(glb)
    found = ra.read_gltf(glb, cinf)
    assert [n for n, _ in found] == ["smooth"]
    rot, tr = measured_errors(found[0][1], ra.encode(found[0][1])[0])
    assert rot <= 0.05 + 1e-4
    ours = ra.import_gltf(glb, cinf)
    src = tmp_path / "smooth.glb"
    src.write_bytes(glb)
    out = tmp_path / "smooth.anim"
    cli("import-gltf", src, "--skeleton", cinf_path, "-o", out)
    assert out.read_bytes() == ours
    # The imported animation is the original within the budget.
    rot, tr = measured_errors(anim.decode(), ours)
    assert rot <= 0.06 and tr <= 0.001
    # The CLI's export of the same animation reads back to the same file.
    cli_glb = tmp_path / "cli.glb"
    cli("export-gltf", anim_path, "--skeleton", cinf_path, "-o", cli_glb)
    assert ra.import_gltf(cli_glb.read_bytes(), cinf) == ours
    with pytest.raises(ValueError, match="model and skin"):
        ra.export_gltf(anim, cinf, model=ra.Cmdl.from_bytes(read("vectors-character", "humanoid.cmdl")))
    with pytest.raises(ValueError):
        ra.read_gltf(b"not a glTF file", cinf)


def test_skinned_character_export():
    s = "vectors-character"
    glb = ra.export_gltf(
        [ra.Anim.from_bytes(read(s, "humanoid_walk.anim")), ra.Anim.from_bytes(read(s, "humanoid_wave.anim"))],
        ra.Cinf.from_bytes(read(s, "humanoid.cinf")),
        names=["walk", "wave"],
        model=ra.Cmdl.from_bytes(read(s, "humanoid.cmdl")),
        skin=ra.Cskr.from_bytes(read(s, "humanoid.cskr")),
    )
    n = struct.unpack_from("<I", glb, 12)[0]
    doc = json.loads(glb[20 : 20 + n])
    assert [a["name"] for a in doc["animations"]] == ["walk", "wave"]
    assert doc["meshes"] and doc["skins"][0]["joints"]


def test_export_names_files_of_another_game_than_the_skeleton():
    s, e = "vectors-character", "vectors-echoes-character"
    humanoid = ra.Cinf.from_bytes(read(s, "humanoid.cinf"))
    with pytest.warns(UserWarning) as caught:
        ra.export_gltf(
            [ra.Anim.from_bytes(read(s, "humanoid_walk.anim")), ra.Anim.from_bytes(read(e, "warden_turn.anim"))],
            humanoid,
            names=["walk", "turn"],
            model=ra.Cmdl.from_bytes(read(e, "warden.cmdl")),
            skin=ra.Cskr.from_bytes(read(s, "humanoid.cskr")),
        )
    mixed = [str(w.message) for w in caught if "neither game" in str(w.message)]
    echoes_on_prime = "is a Metroid Prime 2: Echoes file, the skeleton a Metroid Prime one: neither game plays them together"
    assert mixed == [f"turn {echoes_on_prime}", f"model: the model {echoes_on_prime}"]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ra.export_gltf(ra.Anim.from_bytes(read(s, "humanoid_walk.anim")), humanoid)


@pytest.mark.parametrize(
    "set_name,clip", [("vectors-character", "humanoid_walk"), ("vectors-character", "humanoid_wave"), ("vectors-echoes-character", "warden_walk")]
)
def test_poses_skin_the_model_like_the_skin_vectors(set_name, clip):
    want = json.loads(read(set_name, f"{clip}.skin.json"))
    model = ra.Cmdl.from_bytes(read(set_name, want["cmdl"]))
    skin = ra.Cskr.from_bytes(read(set_name, want["cskr"]))
    skeleton = ra.Cinf.from_bytes(read(set_name, want["cinf"]))
    anim = ra.Anim.from_bytes(read(set_name, want["anim"]))
    pose = ra.pose(anim, skeleton, np.array(want["times"], dtype=np.float32))
    got = pose.skinned_positions(model, skin, skeleton)
    n = want["vertex_count"]
    assert got.shape == (len(want["times"]), model.positions.shape[0], 3)
    np.testing.assert_allclose(got[:, :n], np.array(want["vertices"], dtype=np.float32), rtol=0, atol=1e-5)
    with pytest.raises(ValueError, match="no skeleton"):
        ra.pose(anim, None, 0.0).skinned_positions(model, skin, skeleton)


def test_arguments_and_errors():
    data = read("vectors", "v2_spec_example.anim")
    with pytest.raises(ValueError, match="game"):
        ra.Anim.from_bytes(data, game="mp3")
    with pytest.raises(ValueError, match="decode mode"):
        ra.Anim.from_bytes(data).decode("fast")
    with pytest.raises(ValueError, match="format"):
        ra.dump(data, format="txtr")
    assert ra.detect_format(data) == ("anim", "mp1")
    assert ra.detect_format(read("vectors-echoes", "v2_scale.anim")) == ("anim", "mp2")
    assert ra.detect_format(read("vectors-character", "characters.pak")) == ("pak", "mp1")
    assert isinstance(ra.parse(read("vectors-character", "characters.ancs")), ra.Ancs)
    # bytearray works where bytes do.
    assert ra.Anim.from_bytes(bytearray(data)).to_bytes() == data
    with pytest.raises(TypeError):
        ra.Anim.from_bytes("not bytes")
    with pytest.raises(ValueError, match="not a finite number"):
        ra.pose(ra.Anim.from_bytes(data), None, [0.0, float("nan")])
    findings = ra.verify(read("vectors", "bad_v0_truncated.anim"))
    assert [(f.severity, f.rule, f.offset) for f in findings] == [("error", "parse", 0x8C)]
    assert issubclass(ra.FormatError, ValueError) and issubclass(ra.InternalError, RuntimeError)
    # Too many names (or events) for the animations: the message names which.
    cinf = ra.Cinf.from_bytes(read("vectors", "v2_spec_example.cinf"))
    with pytest.raises(ValueError, match="^2 names for 1 animations"):
        ra.export_gltf([ra.Anim.from_bytes(data)], cinf, names=["a", "b"])


def test_events_and_characters():
    s = "vectors-character"
    ancs = ra.Ancs.from_bytes(read(s, "characters.ancs"))
    humanoid = ancs.characters[0]
    assert humanoid.name == "Humanoid"
    assert [a.name for a in humanoid.animations] == ["Walk", "Wave", "WalkWave"]
    assert "Humanoid" in repr(humanoid)
    pak = ra.Pak.from_bytes(read(s, "characters.pak"))
    evnts = [r for r in pak if r.type == "EVNT"]
    for r in evnts:
        e = r.parse()
        assert isinstance(e, ra.Evnt)
        assert len(e.events) == len(e)
        times = [ev.time for ev in e.events]
        assert times == sorted(times)
        assert e.to_bytes() == r.data[: len(e.to_bytes())]


def test_long_calls_release_the_gil():
    # While another thread decodes an archive, this one keeps running: had the call held the
    # GIL, this loop would stall for the whole call.
    import threading
    import time

    walk = read("vectors", "v2_mf_smooth.anim")

    def run(count):
        pak = ra.Pak.build([("ANIM", i, walk) for i in range(count)])
        done = threading.Event()
        span = {}

        def work():
            start = time.perf_counter()
            pak.decode_anims()
            span["s"] = time.perf_counter() - start
            done.set()

        worker = threading.Thread(target=work)
        stamps = [time.perf_counter()]
        worker.start()
        while not done.is_set():
            stamps.append(time.perf_counter())
        worker.join()
        return span["s"], np.diff(stamps).max()

    count = 500
    span, gap = run(count)
    while span < 0.3 and count < 50_000:  # long enough to tell, in a release build too
        count *= 4
        span, gap = run(count)
    assert span >= 0.3
    # Measured 0.06-0.10 of the call (mostly Python freeing the result). Releasing the GIL
    # between items but re-taking it at once, before this thread could, gave 0.12-0.45; not
    # releasing it while building the arrays gave 0.5-0.6.
    assert gap < 0.25 * span


def test_threads_share_the_work():
    # Calls release the GIL; several threads decoding archives at once get the same results.
    pak = ra.Pak.from_bytes(read("vectors-character", "characters.pak"))
    want = {i: a.to_json() for i, a in pak.decode_anims().items()}
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: pak.decode_anims(), range(8)))
    for r in results:
        assert {i: a.to_json() for i, a in r.items()} == want


def test_reprs_and_help_say_what_objects_are():
    anim = ra.Anim.from_bytes(read("vectors", "v2_spec_example.anim"))
    cinf = ra.Cinf.from_bytes(read("vectors", "v2_spec_example.cinf"))
    pak = ra.Pak.from_bytes(read("vectors-character", "characters.pak"))
    assert repr(anim).startswith("<retroanim.Anim mp1 version 2, 2 channels")
    assert "2 channels × 3 keys" in repr(anim.decode())
    assert repr(cinf) == "<retroanim.Cinf mp1 with 3 bones, 3 names>"
    assert repr(pak).startswith("<retroanim.Pak mp1 with")
    assert repr(pak[0]).startswith("<retroanim.Resource ")
    assert "model space" in repr(ra.pose(anim, cinf, 0.0))
    for obj in (ra.Anim, ra.Animation, ra.Pak, ra.pose, ra.encode, ra.export_gltf, ra.FormatError):
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
    assert ra.__version__


def test_the_stubs_describe_the_module():
    import ast
    import types

    from conftest import ROOT

    tree = ast.parse((ROOT / "crates" / "retroanim-py" / "retroanim.pyi").read_text())
    defs = {n.name: n for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {
        n for n in dir(ra) if not n.startswith("_") and not isinstance(getattr(ra, n), types.ModuleType)
    }
    assert set(defs) == public
    for name, node in defs.items():
        if not isinstance(node, ast.ClassDef) or issubclass(getattr(ra, name), Exception):
            continue
        stubbed = {f.name for f in node.body if isinstance(f, ast.FunctionDef)}
        dunders = ("__len__", "__iter__", "__getitem__", "__contains__", "__bytes__")
        real = {m for m in vars(getattr(ra, name)) if not m.startswith("_") or m in dunders}
        stubbed.discard("__init__")
        assert stubbed == real, name


def test_the_readme_example_runs(capsys):
    from conftest import ROOT

    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python") :]
    code = section[section.index("```python") + len("```python") : section.index("```\n", section.index("```python") + 9)]
    pak = DATA / "vectors-character" / "characters.pak"
    exec(compile(code.replace('"Metroid1.pak"', repr(str(pak))), "README.md", "exec"), {})
    out = capsys.readouterr().out.split("\n")
    assert out[:3] == ["(4, 6, 4)", "(6, 8, 3)", "(6, 29, 3)"]


def test_convert_is_the_clis_and_refuses_scale_unless_dropped(cli, tmp_path):
    chars = DATA / "vectors-echoes-character"
    cinf = ra.Cinf.from_bytes(read("vectors-echoes-character", "warden.cinf"))
    walk = ra.Anim.from_bytes(read("vectors-echoes-character", "warden_walk.anim"))
    turn = ra.Anim.from_bytes(read("vectors-echoes-character", "warden_turn.anim"))
    with pytest.raises(ValueError, match=r"animation 1: .*bone 3 is scaled"):
        ra.convert(cinf, [walk, turn], "mp1")
    skin = ra.Cskr.from_bytes(read("vectors-echoes-character", "warden.cskr"))
    c = ra.convert(cinf, [walk, turn], "mp1", skin=skin, drop_scale=True, evnt_id=0x1234ABCD)
    assert c.bone_map == {i: i + 3 for i in range(8)}
    assert [a.game for a in c.anims] == ["mp1", "mp1"]
    assert any("bone 3 is scaled" in n for n in c.anim_notes[1])
    cli(
        "convert", "--to", "mp1", "--drop-scale", "--evnt", "0x1234ABCD", "--skeleton",
        chars / "warden.cinf", "--skin", chars / "warden.cskr", chars / "warden_walk.anim",
        chars / "warden_turn.anim", "-o", tmp_path,
    )
    assert c.skin.to_bytes() == (tmp_path / "warden.cskr").read_bytes()
    assert ra.convert(cinf, [], "mp1").skin is None
    assert c.cinf.to_bytes() == (tmp_path / "warden.cinf").read_bytes()
    assert c.anims[0].to_bytes() == (tmp_path / "warden_walk.anim").read_bytes()
    assert c.anims[1].to_bytes() == (tmp_path / "warden_turn.anim").read_bytes()
    # Back to Echoes: the keys the original decodes to, bone for bone.
    back = ra.convert(c.cinf, [c.anims[0]], "mp2")
    assert back.anims[0].to_json() == walk.to_json()
    with pytest.raises(ValueError, match="already a Metroid Prime 2: Echoes skeleton"):
        ra.convert(cinf, [], "mp2")
    with pytest.raises(ValueError):
        ra.convert(cinf, [], "mp3")
