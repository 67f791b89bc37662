#!/usr/bin/env node
// Loads a .glb with three.js's GLTFLoader (no browser: our files have no textures), plays each
// of its animations with an AnimationMixer and prints every bone's world position at the given
// times, in glTF's axes, as one JSON line per animation:
//   THREEJS_RESULT {"file", "animation", "three": REVISION, "times": [...], "bones": {NAME: [[x, y, z], ...]}}
// Usage: node pose.mjs FILE.glb T1 T2 ...   (run `npm ci` in this folder first)
import fs from 'fs';

let THREE, GLTFLoader;
try {
  THREE = await import('three');
  ({ GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js'));
} catch (e) {
  console.error('three is not installed: run `npm ci` in tests/threejs (or .ci/install-deps.sh)');
  process.exit(2);
}

const [file, ...rest] = process.argv.slice(2);
if (!file) {
  console.error('usage: node pose.mjs FILE.glb T1 T2 ...');
  process.exit(2);
}
const times = rest.map(Number);
const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);

new GLTFLoader().parse(buffer, '', (gltf) => {
  const scene = gltf.scene;
  // Each clip starts from the rest pose (a clip leaves its last pose on the nodes).
  const rest = [];
  scene.traverse((o) => rest.push([o, o.position.clone(), o.quaternion.clone(), o.scale.clone()]));
  for (const clip of gltf.animations) {
    for (const [o, p, q, s] of rest) {
      o.position.copy(p);
      o.quaternion.copy(q);
      o.scale.copy(s);
    }
    const mixer = new THREE.AnimationMixer(scene);
    // Play once and hold the end: a repeating action wraps t = duration back to 0.
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const bones = {};
    for (const t of times) {
      mixer.setTime(t);
      scene.updateMatrixWorld(true);
      scene.traverse((o) => {
        if (!o.isBone) return;
        const p = new THREE.Vector3();
        o.getWorldPosition(p);
        (bones[o.name] ??= []).push([p.x, p.y, p.z]);
      });
    }
    mixer.stopAllAction();
    console.log('THREEJS_RESULT ' + JSON.stringify({
      file, animation: clip.name, three: THREE.REVISION, times, bones,
    }));
  }
}, (e) => {
  console.error(file + ': three.js cannot load it: ' + (e && e.message ? e.message : e));
  process.exit(1);
});
