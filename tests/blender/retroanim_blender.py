"""Helpers shared by the headless Blender scripts the tests run (check_import.py,
check_skinned.py, roundtrip.py): setup of Debian's Blender, reading our glTF files' extras,
and importing them the way a modder would."""

import json
import math
import struct
import sys
import traceback

import bpy


def patch_numpy(tag):
    """Debian bookworm pairs Blender 3.4's glTF add-on, which still uses the `np.bool` alias
    (gltf2_blender_mesh.py), with NumPy 1.24, which removed it: every mesh import fails with
    AttributeError. Restore the alias (it was exactly the builtin `bool`) and say so."""
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
        print("%s: NumPy %s lacks np.bool; restored the alias for the glTF add-on"
              % (tag, numpy.__version__), flush=True)


def parse_file_times(argv):
    """`-- [--heuristic H[,H]] FILE.glb T1 T2 ... [FILE2.glb T1 ...]` → (heuristics, jobs)."""
    args = argv[argv.index("--") + 1:] if "--" in argv else []
    heuristics = ["TEMPERANCE"]
    jobs = []
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--heuristic":
            heuristics = [h.strip().upper() for h in args[i + 1].split(",") if h.strip()]
            i += 2
            continue
        if a.lower().endswith((".glb", ".gltf")):
            jobs.append((a, []))
        elif jobs:
            jobs[-1][1].append(float(a))
        else:
            raise SystemExit("a time came before any file: " + a)
        i += 1
    if not jobs:
        raise SystemExit("usage: ... -- [--heuristic H[,H]] FILE.glb T1 T2 ...")
    return heuristics, jobs


def gltf_json(path):
    """The glTF JSON of a .glb or .gltf file (to read our extras before importing)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        length, kind = struct.unpack_from("<II", data, 12)
        if kind != 0x4E4F534A:
            raise ValueError(path + ": first GLB chunk is not JSON")
        return json.loads(data[20:20 + length].decode("utf-8"))
    return json.loads(data.decode("utf-8"))


def file_fps(doc):
    """The frame rate our exporter records in the animation extras (glTF stores seconds,
    Blender keys frames), else 30."""
    for anim in doc.get("animations", []):
        fps = (anim.get("extras") or {}).get("fps")
        if fps:
            return max(1, int(round(fps)))
    return 30


def armature():
    arms = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    if len(arms) != 1:
        raise RuntimeError("expected one armature after import, found %d" % len(arms))
    return arms[0]


def activate(arm, track_name):
    """Makes the action the importer stashed under `track_name` the active one."""
    ad = arm.animation_data
    if ad is None:
        raise RuntimeError("the armature has no animation data")
    chosen = None
    for track in ad.nla_tracks:
        track.mute = True
        if track.name == track_name and track.strips:
            chosen = track.strips[0].action
    if chosen is None:
        names = [t.name for t in ad.nla_tracks]
        raise RuntimeError("no NLA track named %r (have %r)" % (track_name, names))
    ad.action = chosen


def set_time(fps, t):
    """Steps the scene to `t` seconds (whole frame plus subframe)."""
    frame = t * fps
    whole = math.floor(frame)
    bpy.context.scene.frame_set(int(whole), subframe=frame - whole)


def import_file(path, heuristic):
    """Empty scene at the file's frame rate, then Blender's own glTF importer with an explicit
    bone heuristic. Returns (glTF JSON, fps, armature object, add-on version)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    doc = gltf_json(path)
    fps = file_fps(doc)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0
    result = bpy.ops.import_scene.gltf(
        filepath=path, bone_heuristic=heuristic, guess_original_bind_pose=True)
    if "FINISHED" not in result:
        raise RuntimeError("import failed: %r" % (result,))
    import addon_utils
    addon = [m for m in addon_utils.modules() if m.__name__ == "io_scene_gltf2"]
    version = ".".join(map(str, addon[0].bl_info["version"])) if addon else "?"
    return doc, fps, armature(), version


def run_main(main):
    """Runs a script's `main`: an uncaught error prints its traceback and exits 1, since Blender
    itself exits 0 after a script that failed."""
    try:
        main()
    except SystemExit:
        raise
    except Exception:
        traceback.print_exc()
        sys.exit(1)


def run_checks(tag, run):
    """`run(path, heuristic, times)` for every file and bone heuristic of the command line
    (`parse_file_times`), under `run_main`."""
    def main():
        patch_numpy(tag)
        heuristics, jobs = parse_file_times(sys.argv)
        for path, times in jobs:
            for h in heuristics:
                run(path, h, times)
    run_main(main)
