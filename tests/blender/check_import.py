"""Import glTF files exported by `retroanim export-gltf` into Blender, as a modder would, and
print where every bone's head is in world space at the given times.

Run headless:

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/check_import.py -- \
        [--heuristic TEMPERANCE,BLENDER,FORTUNE] FILE.glb T1 T2 ... [FILE2.glb T1 ...]

Each FILE (a token ending in .glb or .gltf) is followed by the times, in seconds, to sample.
For every file and every bone heuristic the script starts from an empty scene, sets the scene
frame rate from the file's animation extras (`fps`; glTF stores seconds, Blender keys frames),
imports with Blender's own glTF add-on and the explicit `bone_heuristic`, activates each glTF
animation in turn and steps to each time. It prints one line per (file, heuristic, animation):

    RETROANIM_RESULT {"file": ..., "heuristic": ..., "animation": ..., "fps": ...,
                      "times": [...], "bones": {"NAME": [[x, y, z], ...], ...}, ...}

with world-space head positions (armature matrix_world @ pose bone head) in Blender's Z-up
axes. Blender's importer undoes the exporter's Y-up swizzle, so these are Retro model-space
coordinates, comparable with `retroanim pose`'s model_translation.
"""

import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from retroanim_blender import activate, import_file, run_checks, set_time  # noqa: E402


def sample(arm, fps, times):
    out = {b.name: [] for b in arm.pose.bones}
    for t in times:
        set_time(fps, t)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        ev = arm.evaluated_get(depsgraph)
        for pb in ev.pose.bones:
            p = ev.matrix_world @ pb.head
            out[pb.name].append([p.x, p.y, p.z])
    return out


def run(path, heuristic, times):
    doc, fps, arm, version = import_file(path, heuristic)
    for anim in doc.get("animations", []):
        name = anim.get("name", "")
        activate(arm, name)
        bones = sample(arm, fps, times)
        print("RETROANIM_RESULT " + json.dumps({
            "file": path,
            "heuristic": heuristic,
            "animation": name,
            "fps": fps,
            "blender": bpy.app.version_string,
            "gltf_addon": version,
            "times": times,
            "bones": bones,
        }), flush=True)


run_checks("check_import", run)
