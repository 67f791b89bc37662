"""Import skinned character GLBs exported by `retroanim export-gltf --model ... --skin ...` into
Blender, as a modder would, and print where every mesh vertex is after Blender's own armature
deformation at the given times.

Run headless:

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/check_skinned.py -- \
        [--heuristic TEMPERANCE,BLENDER] FILE.glb T1 T2 ... [FILE2.glb T1 ...]

Each FILE (a token ending in .glb or .gltf) is followed by the times, in seconds, to sample.
For every file and bone heuristic the script starts from an empty scene, sets the scene frame
rate from the file's animation extras (`fps`), imports with Blender's glTF add-on
(`guess_original_bind_pose=True`, the default: the bind pose comes from the inverse bind
matrices, which is what our skin relies on for bone 3), activates each glTF animation in turn,
steps to each time and reads the depsgraph-evaluated mesh (`evaluated_get(depsgraph).to_mesh()`,
world matrix applied). It prints one line per (file, heuristic, animation):

    RETROANIM_SKIN {"file": ..., "heuristic": ..., "animation": ..., "fps": ..., "times": [...],
                    "objects": [[name, vertex count], ...],
                    "rest": [[x, y, z] per vertex], "posed": [[[x, y, z] per vertex] per time]}

`rest` is the undeformed mesh data (world matrix applied), so a caller can tell which vertex is
which by its bind position; vertices of several mesh objects are concatenated in object-name
order. Blender's importer undoes the exporter's Y-up swizzle, so all coordinates are Retro
model-space (Z up) coordinates.

Give one animation per file: when Blender switches actions, a bone the new action does not key
keeps the pose the previous action left (glTF would reset it to the node's default), so a
second animation's pose can be stale in Blender though the file is right.

This script is separate from check_import.py (bone heads only), which other tests drive.
"""

import json
import math
import struct
import sys
import traceback

import bpy


def patch_numpy():
    """Debian bookworm pairs Blender 3.4's glTF add-on, which still uses the `np.bool` alias,
    with NumPy 1.24, which removed it (see check_import.py). Restore the alias."""
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
        print("check_skinned: NumPy %s lacks np.bool; restored the alias for the glTF add-on"
              % numpy.__version__, flush=True)


def parse_args(argv):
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


def scene_fps(doc):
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


def meshes():
    objs = sorted((o for o in bpy.context.scene.objects if o.type == "MESH"),
                  key=lambda o: o.name)
    if not objs:
        raise RuntimeError("the import made no mesh object")
    return objs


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


def xyz(v):
    return [v.x, v.y, v.z]


def rest_positions(objs):
    out = []
    for o in objs:
        m = o.matrix_world
        out.extend(xyz(m @ v.co) for v in o.data.vertices)
    return out


def posed_positions(objs, fps, times):
    scene = bpy.context.scene
    out = []
    for t in times:
        frame = t * fps
        whole = math.floor(frame)
        scene.frame_set(int(whole), subframe=frame - whole)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        coords = []
        for o in objs:
            ev = o.evaluated_get(depsgraph)
            me = ev.to_mesh()
            try:
                m = ev.matrix_world
                coords.extend(xyz(m @ v.co) for v in me.vertices)
            finally:
                ev.to_mesh_clear()
        out.append(coords)
    return out


def run(path, heuristic, times):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    doc = gltf_json(path)
    fps = scene_fps(doc)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0
    result = bpy.ops.import_scene.gltf(
        filepath=path, bone_heuristic=heuristic, guess_original_bind_pose=True)
    if "FINISHED" not in result:
        raise RuntimeError("import failed: %r" % (result,))
    arm = armature()
    objs = meshes()
    rest = rest_positions(objs)
    import addon_utils
    addon = [m for m in addon_utils.modules() if m.__name__ == "io_scene_gltf2"]
    version = ".".join(map(str, addon[0].bl_info["version"])) if addon else "?"
    for anim in doc.get("animations", []):
        name = anim.get("name", "")
        activate(arm, name)
        posed = posed_positions(objs, fps, times)
        print("RETROANIM_SKIN " + json.dumps({
            "file": path,
            "heuristic": heuristic,
            "animation": name,
            "fps": fps,
            "blender": bpy.app.version_string,
            "gltf_addon": version,
            "times": times,
            "objects": [[o.name, len(o.data.vertices)] for o in objs],
            "rest": rest,
            "posed": posed,
        }), flush=True)


def main():
    patch_numpy()
    heuristics, jobs = parse_args(sys.argv)
    for path, times in jobs:
        for h in heuristics:
            run(path, h, times)


try:
    main()
except SystemExit:
    raise
except Exception:
    traceback.print_exc()
    sys.exit(1)
