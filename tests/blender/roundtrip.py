"""The modder's round trip through Blender: import a GLB written by `retroanim export-gltf`, key a
change on one bone, export with Blender's own glTF exporter, and report where every bone's head
is at every frame of the edited action, so that `retroanim import-gltf` of Blender's file can be
checked against what Blender shows.

Run headless (one Blender start for any number of jobs):

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/roundtrip.py -- \
        IN.glb OUT.glb REPORT.json [JOB OPTIONS] [IN2.glb OUT2.glb REPORT2.json [JOB OPTIONS]] ...

Options after a job's three files apply to that job; options before the first job are defaults
for every job:

    --heuristic H   the importer's bone heuristic: TEMPERANCE (the default of Blender 3.4's
                    add-on, and ours), BLENDER or FORTUNE
    --bone NAME     the bone to edit (default: the first bone, in armature order, that has a
                    parent and a child, so the edit moves other bones too)
    --frame F       the frame to key the change at (default: the middle frame)
    --angle DEG     rotation added to the bone there, about its local axis --axis (default 30)
    --axis X,Y,Z    that axis, in the pose bone's local space (default 1,0,0)
    --offset X,Y,Z  location added there, in the pose bone's local space (default 0.05,0,0;
                    moves the bone's own head, not only its children)
    --fps N         scene frame rate (default: the file's animation extras `fps`, else 30)

What the script does, and why:

* Scene fps. glTF stores seconds; Blender's importer puts each key at time x scene fps and its
  exporter writes frame / scene fps back. The factory scene runs at 24 fps, so the scene is set
  to the animation's own rate first (our exporter records it as `fps` in the animation extras),
  as check_import.py does: every engine frame lands on a Blender frame.
* Frame range. Our key times are frame x key_interval, and MP1 intervals are truncated to
  microseconds (0.033333 s), so the last key lands just before its whole frame (28.9997 rather
  than 29). Blender's exporter samples whole frames from the action's frame range and would
  drop the last frame; the action gets a manual frame range 0..round(last key) instead, and the
  scene's playback range the same.
* The edit. At the edit frame the pose bone's animated rotation is multiplied by the added
  rotation (in its local space) and its location offset, and both are keyed (LINEAR, like the
  imported keys) into the active action, overwriting the key there, so the exported animation
  differs from the original around that frame. The bone's values at the first and last frames
  are keyed as they were first: a bone the file does not animate has no fcurves, and a lone
  key would hold for the whole action. So the edit ramps in and out between those keys and
  frame 0 stays the original's.
* Export. `export_scene.gltf` as GLB, +Y up, animations on, `export_force_sampling` with a
  frame step of 1 (one sample per scene frame, which is one per engine frame), custom
  properties (extras) off so joints are matched by name only. Blender writes joints with its
  own rest rotations (what the heuristic chose), an extra node for the armature object and
  scale channels; `retroanim import-gltf` handles those.
* Report. After the edit, every whole frame 0..last is evaluated and each bone's head is taken
  in world space (armature matrix_world @ pose bone head), in Blender's Z-up axes, which are
  Retro model space because Blender's importer undoes our exporter's Y-up swizzle. The heads
  before the edit are reported too. REPORT.json:

    {"input": ..., "output": ..., "heuristic": ..., "fps": 30, "frames": [0, 1, ...],
     "times": [0.0, 0.0333, ...], "animation": NAME, "blender": "3.4.1", "gltf_addon": "3.4.50",
     "edit": {"bone": NAME, "frame": F, "angle": DEG, "axis": [...], "offset": [...]},
     "bones": {NAME: [[x, y, z] per frame]}, "original_bones": {NAME: [[x, y, z] per frame]}}
"""

import json
import math
import os
import sys

import bpy
from mathutils import Quaternion, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from retroanim_blender import armature, file_fps, gltf_json, patch_numpy, run_main  # noqa: E402


def vector(text):
    parts = [float(p) for p in text.split(",")]
    if len(parts) != 3:
        raise SystemExit("expected X,Y,Z, got " + text)
    return parts


OPTIONS = {
    "--heuristic": ("heuristic", lambda s: s.strip().upper()),
    "--bone": ("bone", str),
    "--frame": ("frame", int),
    "--angle": ("angle", float),
    "--axis": ("axis", vector),
    "--offset": ("offset", vector),
    "--fps": ("fps", int),
}

USAGE = "usage: ... -- [OPTIONS] IN.glb OUT.glb REPORT.json [OPTIONS] [IN2 OUT2 REPORT2 ...]"


def parse_args(argv):
    args = argv[argv.index("--") + 1:] if "--" in argv else []
    defaults = {"heuristic": "TEMPERANCE", "bone": None, "frame": None, "angle": 30.0,
                "axis": [1.0, 0.0, 0.0], "offset": [0.05, 0.0, 0.0], "fps": None}
    jobs = []
    pending = []
    i = 0
    while i < len(args):
        a = args[i]
        if a in OPTIONS:
            if i + 1 >= len(args):
                raise SystemExit(a + " needs a value; " + USAGE)
            if pending:
                raise SystemExit("options must follow a job's three files; " + USAGE)
            key, conv = OPTIONS[a]
            target = jobs[-1] if jobs else defaults
            target[key] = conv(args[i + 1])
            i += 2
            continue
        if a.startswith("--"):
            raise SystemExit("unknown option " + a + "; " + USAGE)
        pending.append(a)
        if len(pending) == 3:
            job = dict(defaults)
            job["input"], job["output"], job["report"] = pending
            jobs.append(job)
            pending = []
        i += 1
    if pending or not jobs:
        raise SystemExit(USAGE)
    for job in jobs:
        if job["heuristic"] not in ("TEMPERANCE", "BLENDER", "FORTUNE"):
            raise SystemExit("unknown bone heuristic " + job["heuristic"])
    return jobs


def heads(arm, frames):
    """World-space head of every bone at every whole frame."""
    scene = bpy.context.scene
    out = {b.name: [] for b in arm.pose.bones}
    for f in frames:
        scene.frame_set(f)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        ev = arm.evaluated_get(depsgraph)
        for pb in ev.pose.bones:
            p = ev.matrix_world @ pb.head
            out[pb.name].append([p.x, p.y, p.z])
    return out


def pick_bone(arm, wanted):
    if wanted is not None:
        if wanted not in arm.pose.bones:
            raise RuntimeError("no bone %r (have %r)" % (wanted, [b.name for b in arm.pose.bones]))
        return arm.pose.bones[wanted]
    for pb in arm.pose.bones:
        if pb.parent is not None and pb.children:
            return pb
    return arm.pose.bones[0]


def key_linear(action, data_path, frame):
    """The keys just inserted at `frame` on `data_path` interpolate LINEAR like the imported
    ones (the user default is BEZIER, whose handles would bend the neighbouring segments)."""
    for fc in action.fcurves:
        if fc.data_path == data_path:
            for k in fc.keyframe_points:
                if abs(k.co.x - frame) < 0.01:
                    k.interpolation = "LINEAR"
            fc.update()


def key(action, pb, frame):
    """Keys the pose bone's rotation and location as they are now, at `frame`."""
    for prop in ("rotation_quaternion", "location"):
        if not pb.keyframe_insert(prop, frame=frame):
            raise RuntimeError("could not key %s of %s" % (prop, pb.name))
        key_linear(action, 'pose.bones["%s"].%s' % (bpy.utils.escape_identifier(pb.name), prop),
                   frame)


def run(job):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    doc = gltf_json(job["input"])
    fps = job["fps"] or file_fps(doc)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0
    result = bpy.ops.import_scene.gltf(
        filepath=job["input"], bone_heuristic=job["heuristic"], guess_original_bind_pose=True)
    if "FINISHED" not in result:
        raise RuntimeError("import failed: %r" % (result,))
    arm = armature()
    ad = arm.animation_data
    if ad is None or ad.action is None:
        raise RuntimeError("the import left no active action on the armature")
    action = ad.action
    anim_names = [t.name for t in ad.nla_tracks]
    # Whole frames up to the last key (see the module doc on microsecond intervals).
    last = int(round(action.frame_range[1]))
    if last < 1:
        raise RuntimeError("the action is a single frame (%r)" % (tuple(action.frame_range),))
    action.use_frame_range = True
    action.frame_start = 0
    action.frame_end = last
    scene.frame_start = 0
    scene.frame_end = last
    frames = list(range(0, last + 1))
    original = heads(arm, frames)

    # The edit: one bone, one frame, rotation and location keyed over the animated values.
    pb = pick_bone(arm, job["bone"])
    frame = job["frame"] if job["frame"] is not None else last // 2
    if not 0 <= frame <= last:
        raise RuntimeError("edit frame %d outside 0..%d" % (frame, last))
    pb.rotation_mode = "QUATERNION"
    # Pin the first and last frames to what they show now: a bone the file does not animate
    # has no fcurves, and a lone key on a new fcurve would hold for the whole action.
    for f in sorted({0, last} - {frame}):
        scene.frame_set(f)
        key(action, pb, f)
    scene.frame_set(frame)
    added = Quaternion(Vector(job["axis"]).normalized(), math.radians(job["angle"]))
    pb.rotation_quaternion = pb.rotation_quaternion @ added
    pb.location = pb.location + Vector(job["offset"])
    key(action, pb, frame)
    edited = heads(arm, frames)

    result = bpy.ops.export_scene.gltf(
        filepath=job["output"],
        export_format="GLB",
        export_yup=True,
        export_animations=True,
        export_force_sampling=True,
        export_frame_step=1,
        export_frame_range=True,
        export_extras=False,
        export_def_bones=False,
        export_optimize_animation_size=False,
    )
    if "FINISHED" not in result:
        raise RuntimeError("export failed: %r" % (result,))

    import addon_utils
    addon = [m for m in addon_utils.modules() if m.__name__ == "io_scene_gltf2"]
    version = ".".join(map(str, addon[0].bl_info["version"])) if addon else "?"
    report = {
        "input": job["input"],
        "output": job["output"],
        "heuristic": job["heuristic"],
        "fps": fps,
        "frames": frames,
        "times": [f / fps for f in frames],
        "animation": anim_names[0] if anim_names else action.name,
        "blender": bpy.app.version_string,
        "gltf_addon": version,
        "edit": {"bone": pb.name, "frame": frame, "angle": job["angle"],
                 "axis": job["axis"], "offset": job["offset"]},
        "bones": edited,
        "original_bones": original,
    }
    with open(job["report"], "w") as f:
        json.dump(report, f)
    print("roundtrip: %s (%s) -> %s: edited %s at frame %d of 0..%d at %d fps"
          % (job["input"], job["heuristic"], job["output"], pb.name, frame, last, fps), flush=True)


def main():
    patch_numpy("roundtrip")
    for job in parse_args(sys.argv):
        run(job)


run_main(main)
