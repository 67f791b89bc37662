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
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from retroanim_blender import activate, import_file, run_checks, set_time  # noqa: E402


def meshes():
    objs = sorted((o for o in bpy.context.scene.objects if o.type == "MESH"),
                  key=lambda o: o.name)
    if not objs:
        raise RuntimeError("the import made no mesh object")
    return objs


def xyz(v):
    return [v.x, v.y, v.z]


def rest_positions(objs):
    out = []
    for o in objs:
        m = o.matrix_world
        out.extend(xyz(m @ v.co) for v in o.data.vertices)
    return out


def posed_positions(objs, fps, times):
    out = []
    for t in times:
        set_time(fps, t)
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
    doc, fps, arm, version = import_file(path, heuristic)
    objs = meshes()
    rest = rest_positions(objs)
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


run_checks("check_skinned", run)
