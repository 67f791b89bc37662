// retroanim view: the page's logic. The server (same origin, under the session's base path)
// lists characters at api/characters, builds a GLB per character + animation at api/glb and
// parses uploads at api/upload. Everything shown in 3D is three.js playing that GLB; the scene
// root is never moved, so joint world positions are the exporter's (glTF Y up: Retro
// (x, y, z) is glTF (x, z, −y)).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const $ = (id) => document.getElementById(id);
const POI_TYPES = { 0: 'Loop', 1: 'EmptyBool', 2: 'EmptyInt32', 4: 'SoundInt32', 5: 'Particle', 6: 'UserEvent', 7: 'RandRate', 8: 'Sound' };
const EPS = 1e-6;

const state = {
  characters: [],
  character: null, // its list entry
  anim: null, // its list entry
  glb: null, // ArrayBuffer of the model shown
  model: null, // { scene, mixer, action, bones, markers, helper }
  time: 0,
  playing: false,
  loading: 0,
  loaded: 0, // GLBs shown so far (the test waits on it)
  picked: null,
  hovered: null,
  fitFor: null, // the character the camera was fitted to
  request: 0, // the newest GLB request; older answers are dropped
};

// ---------- 3D ----------
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
$('viewport').appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1b1d22);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
camera.position.set(3, 2, 4);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = true;
scene.add(new THREE.HemisphereLight(0xdde6ff, 0x30281f, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(3, 6, 4);
scene.add(sun);
let grid = new THREE.GridHelper(10, 20, 0x556070, 0x333842);
scene.add(grid);

function resize() {
  const r = $('stage').getBoundingClientRect();
  const w = Math.max(1, Math.floor(r.width));
  const h = Math.max(1, Math.floor(r.height));
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
new ResizeObserver(resize).observe($('stage'));
resize();

// ---------- helpers ----------
const hex = (id) => '0x' + (id >>> 0).toString(16).toUpperCase().padStart(8, '0');
const fmt = (x, d = 4) => (Object.is(x, -0) ? 0 : x).toFixed(d);

function setStatus(text) { $('status').textContent = text; }

function showError(lines) {
  $('error-text').textContent = lines.join('\n');
  $('error').hidden = false;
}
$('error-close').addEventListener('click', () => { $('error').hidden = true; });

function busy(delta, text) {
  state.loading += delta;
  $('loading').hidden = state.loading === 0;
  if (text) $('loading-text').textContent = text;
  document.body.style.cursor = state.loading ? 'progress' : '';
}

async function api(path, init) {
  const res = await fetch(path, init);
  if (!res.ok) throw new Error((await res.text()).trim() || res.status + ' ' + res.statusText);
  return res;
}

// ---------- the list ----------
async function loadList() {
  busy(1, 'Reading characters…');
  try {
    const data = await (await api('api/characters')).json();
    state.characters = data.characters;
    renderList(data);
    const n = data.characters.length;
    const a = data.characters.reduce((s, c) => s + c.animations.length, 0);
    setStatus(`${n} character${n === 1 ? '' : 's'}, ${a} animation${a === 1 ? '' : 's'}`);
    // Keep the selection when its character is still there.
    if (state.character) {
      const c = data.characters.find((x) => x.file_name === state.character.file_name);
      const an = c && c.animations.find((x) => x.id === state.anim.id && !x.error);
      if (c && an) { state.character = c; state.anim = an; markSelected(); } else { clearModel(); }
    }
  } catch (e) {
    showError(['retroanim: ' + e.message]);
    setStatus('no characters');
  } finally {
    busy(-1);
  }
}

function renderList(data) {
  const list = $('list');
  list.replaceChildren();
  const open = data.characters.length <= 4;
  for (const c of data.characters) {
    const d = document.createElement('details');
    d.className = 'character';
    d.open = open;
    d.dataset.name = c.name.toLowerCase();
    const s = document.createElement('summary');
    s.textContent = c.name;
    const meta = document.createElement('span');
    meta.className = 'meta';
    meta.textContent = `${c.archive ? c.archive.split(/[\\/]/).pop() : 'loose files'} · CINF ${hex(c.skeleton)} · ${c.mesh === 'model' ? 'model' : 'bone mesh'}`;
    s.appendChild(meta);
    d.appendChild(s);
    if (c.note) {
      const n = document.createElement('div');
      n.className = 'note';
      n.textContent = c.note;
      d.appendChild(n);
    }
    const ul = document.createElement('ul');
    ul.className = 'anims';
    for (const a of c.animations) {
      const li = document.createElement('li');
      const b = document.createElement('button');
      b.type = 'button';
      b.dataset.character = c.index;
      b.dataset.anim = a.id;
      b.dataset.name = a.name.toLowerCase();
      const t = document.createElement('span');
      t.textContent = a.name;
      const m = document.createElement('span');
      m.className = 'meta';
      if (a.error) {
        b.classList.add('broken');
        b.disabled = true;
        m.textContent = `${hex(a.id)} · ${a.error}`;
      } else {
        m.textContent = `${hex(a.id)} · v${a.version} · ${fmt(a.duration, 3)} s · ${a.frames.length} keys` +
          (a.events.length ? ` · ${a.events.length} events` : '') + (a.problems.length ? ' · ⚠' : '');
        if (a.problems.length) b.title = a.problems.join('\n');
        b.addEventListener('click', () => select(c, a));
      }
      b.append(t, m);
      li.appendChild(b);
      ul.appendChild(li);
    }
    d.appendChild(ul);
    // The ANCS's blends and random sets, each ANIM of them a link to its clip.
    const sets = c.ancs_animations.filter((x) => x.anim_ids.length !== 1 || (x.kind && x.kind !== 'Play'));
    if (sets.length) {
      const box = document.createElement('div');
      box.className = 'sets';
      for (const set of sets) {
        const row = document.createElement('div');
        row.textContent = `${set.name} (${set.kind ?? 'unresolved'}): `;
        for (const id of set.anim_ids) {
          const a = c.animations.find((x) => x.id === id);
          const b = document.createElement('button');
          b.type = 'button';
          b.className = 'link';
          b.textContent = a ? a.name : hex(id);
          if (a && !a.error) b.addEventListener('click', () => select(c, a)); else b.disabled = true;
          row.appendChild(b);
        }
        box.appendChild(row);
      }
      d.appendChild(box);
    }
    list.appendChild(d);
  }
  $('failures').textContent = data.failures.map((f) => 'retroanim: ' + f).join('\n');
  applyFilter();
}

function applyFilter() {
  const q = $('filter').value.trim().toLowerCase();
  for (const d of $('list').children) {
    let any = !q || d.dataset.name.includes(q);
    for (const b of d.querySelectorAll('.anims button')) {
      const show = !q || d.dataset.name.includes(q) || b.dataset.name.includes(q);
      b.parentElement.hidden = !show;
      any ||= show;
    }
    d.hidden = !any;
    if (q && any) d.open = true;
  }
}
$('filter').addEventListener('input', applyFilter);

function markSelected() {
  for (const b of document.querySelectorAll('.anims button')) {
    b.classList.toggle('selected', !!state.anim && +b.dataset.character === state.character.index && +b.dataset.anim === state.anim.id);
  }
}

// ---------- loading a GLB ----------
function select(c, a) {
  state.character = c;
  state.anim = a;
  state.time = 0;
  markSelected();
  loadModel(true);
}

/** Fetches and shows the GLB of the selection; `autoplay`: start playing (else keep). */
async function loadModel(autoplay) {
  const c = state.character;
  const a = state.anim;
  if (!c || !a) return;
  const play = autoplay === true || state.playing;
  const req = ++state.request;
  const q = new URLSearchParams({
    character: c.index, anim: a.id, decode: $('decode').value, root: $('root').checked ? '1' : '0',
  });
  busy(1, `Building ${c.name} · ${a.name}…`);
  try {
    const res = await api('api/glb?' + q);
    const problems = JSON.parse(res.headers.get('X-Retroanim-Problems') || '[]');
    const buf = await res.arrayBuffer();
    const gltf = await new Promise((ok, fail) => new GLTFLoader().parse(buf, '', ok, fail));
    if (req !== state.request) return;
    show(gltf, buf, problems, play);
  } catch (e) {
    if (req === state.request) showError([`retroanim: ${c.name}: ${e.message || e}`]);
  } finally {
    busy(-1);
  }
}

function clearModel() {
  const m = state.model;
  if (m) {
    scene.remove(m.scene, m.helper, m.markerGroup);
    m.mixer.stopAllAction();
  }
  state.model = null;
  state.glb = null;
  state.picked = state.hovered = null;
  state.playing = false;
  $('empty').hidden = false;
  $('bone-info').hidden = true;
  $('notes').textContent = '';
  for (const id of ['prev', 'play', 'next', 'save', 'scrub']) $(id).disabled = true;
  renderTimeline();
}

function show(gltf, buf, problems, play) {
  const keep = state.picked && state.picked.userData.bone_id;
  clearModel();
  const root = gltf.scene;
  const bones = [];
  // CINF bones only: a scaled Echoes root's helper joint (extras unscaled_joint_of) is no bone.
  root.traverse((o) => { if (o.isBone && o.userData.bone_id !== undefined) bones.push(o); });
  const mixer = new THREE.AnimationMixer(root);
  const clip = gltf.animations[0];
  const action = clip ? mixer.clipAction(clip) : null;
  if (action) {
    // Time is ours (see pose()): played once, held at the end, never wrapped by three.js.
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
  }
  scene.add(root);
  const helper = new THREE.SkeletonHelper(root);
  helper.material.depthTest = false;
  helper.material.transparent = true;
  helper.renderOrder = 10;
  scene.add(helper);
  const markerGroup = new THREE.Group();
  scene.add(markerGroup);
  state.model = { scene: root, mixer, action, bones, helper, markerGroup, markers: [] };
  state.glb = buf;
  pose(Math.min(state.time, state.anim.duration));
  fitCamera();
  // Joint markers sized to the model, for picking.
  const size = state.modelSize || 1;
  const geo = new THREE.SphereGeometry(size * 0.012, 10, 8);
  for (const b of bones) {
    const mat = new THREE.MeshBasicMaterial({ color: 0x5fb3ff, depthTest: false, transparent: true });
    const mk = new THREE.Mesh(geo, mat);
    mk.renderOrder = 11;
    mk.userData.bone = b;
    markerGroup.add(mk);
    state.model.markers.push(mk);
    if (keep !== undefined && b.userData.bone_id === keep) state.picked = b;
  }
  applyToggles();
  $('empty').hidden = true;
  for (const id of ['prev', 'play', 'next', 'save', 'scrub']) $(id).disabled = false;
  $('notes').textContent = problems.join('\n');
  renderTimeline();
  state.playing = play;
  state.loaded += 1;
  setStatus(`${state.character.name} · ${state.anim.name} (${hex(state.anim.id)}) · ${state.character.mesh === 'model' ? 'model' : 'bone mesh'}`);
}

/** Frames the pose shown, when another animation is picked (toggles keep the camera). */
function fitCamera() {
  const m = state.model;
  const key = state.character.file_name + ' ' + state.anim.id;
  if (!m || state.fitFor === key) return;
  state.fitFor = key;
  // The skinned box of this pose (three.js caches a skinned mesh's box; compute it anew).
  m.scene.traverse((o) => { if (o.isSkinnedMesh) o.computeBoundingBox(); });
  const box = new THREE.Box3().setFromObject(m.scene);
  const p = new THREE.Vector3();
  for (const b of m.bones) box.expandByPoint(b.getWorldPosition(p));
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, 0, -1), new THREE.Vector3(1, 2, 1));
  const size = Math.max(box.getSize(new THREE.Vector3()).length(), 1e-3);
  const center = box.getCenter(new THREE.Vector3());
  state.modelSize = size;
  camera.near = size / 200;
  camera.far = size * 200;
  const fit = size / 2 / Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2);
  camera.position.copy(center).add(new THREE.Vector3(0.9, 0.55, 1.3).normalize().multiplyScalar(fit * 0.9));
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  scene.remove(grid);
  // A floor a little wider than the model, the camera outside it (lines that pass behind
  // the camera are lost by some software renderers).
  const step = Math.pow(10, Math.floor(Math.log10(size))) / 4;
  const cells = 2 * Math.ceil((1.5 * size) / step);
  grid = new THREE.GridHelper(cells * step, cells, 0x556070, 0x333842);
  grid.position.set(center.x, 0, center.z);
  grid.visible = $('grid').checked;
  scene.add(grid);
}

// ---------- time ----------
function pose(t) {
  const a = state.anim;
  const m = state.model;
  state.time = Math.max(0, Math.min(t, a ? a.duration : 0));
  if (m && m.action) {
    m.action.time = state.time;
    m.mixer.update(0);
  }
  if (m) {
    m.scene.updateMatrixWorld(true);
    const p = new THREE.Vector3();
    for (const mk of m.markers) mk.position.copy(mk.userData.bone.getWorldPosition(p));
  }
  updateClock();
}

function frameOf(t) { return state.anim && state.anim.interval > 0 ? t / state.anim.interval : 0; }

function updateClock() {
  const a = state.anim;
  if (!a) { $('clock').textContent = '–'; return; }
  const f = frameOf(state.time);
  const whole = Math.abs(f - Math.round(f)) < 1e-4;
  const keyed = whole && a.frames.includes(Math.round(f));
  const last = a.frames.length ? a.frames[a.frames.length - 1] : 0;
  $('clock').textContent = `${fmt(state.time, 4)} s · frame ${whole ? Math.round(f) : f.toFixed(2)} / ${last}${keyed ? ' (key)' : ''}`;
  $('scrub').value = String(state.time);
  $('play').textContent = state.playing ? 'Pause' : 'Play';
}

function step(dir) {
  const a = state.anim;
  if (!a || !(a.interval > 0)) return;
  state.playing = false;
  const f = frameOf(state.time);
  let n = dir > 0 ? Math.floor(f + 1e-4) + 1 : Math.ceil(f - 1e-4) - 1;
  const last = Math.floor(a.duration / a.interval + 1e-4);
  if (n > last) n = $('loop').checked ? 0 : last;
  if (n < 0) n = $('loop').checked ? last : 0;
  pose(n * a.interval);
}

function togglePlay() {
  if (!state.model) return;
  if (!state.playing && state.time >= state.anim.duration - EPS && !$('loop').checked) pose(0);
  state.playing = !state.playing;
  updateClock();
}

function renderTimeline() {
  const a = state.anim && state.model ? state.anim : null;
  const marks = $('marks');
  const events = $('events');
  marks.replaceChildren();
  events.replaceChildren();
  $('scrub').max = a ? String(a.duration) : '1';
  if (!a || !(a.duration > 0)) return;
  for (const f of a.frames) {
    const k = document.createElement('div');
    k.className = 'key';
    k.style.left = `${Math.min(100, (100 * f * a.interval) / a.duration)}%`;
    k.title = `key: frame ${f} (${fmt(f * a.interval, 4)} s)`;
    marks.appendChild(k);
  }
  for (const e of a.events) {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'event';
    b.style.left = `${Math.max(0, Math.min(100, (100 * e.time.seconds) / a.duration))}%`;
    b.title = `${e.name} (${e.kind}, ${POI_TYPES[e.poi_type] ?? 'type ' + e.poi_type}) at ${fmt(e.time.seconds, 4)} s`;
    b.setAttribute('aria-label', b.title);
    b.addEventListener('click', () => { state.playing = false; pose(e.time.seconds); });
    events.appendChild(b);
  }
}

$('scrub').addEventListener('input', () => { state.playing = false; pose(parseFloat($('scrub').value)); });
$('play').addEventListener('click', togglePlay);
$('prev').addEventListener('click', () => step(-1));
$('next').addEventListener('click', () => step(1));
$('root').addEventListener('change', () => loadModel(false));
$('decode').addEventListener('change', () => loadModel(false));
$('skeleton').addEventListener('change', applyToggles);
$('grid').addEventListener('change', applyToggles);

function applyToggles() {
  grid.visible = $('grid').checked;
  if (state.model) {
    state.model.helper.visible = $('skeleton').checked;
    state.model.markerGroup.visible = $('skeleton').checked;
  }
}

document.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== 'range' && e.target.type !== 'checkbox') return;
  if (e.target instanceof HTMLSelectElement) return;
  if (e.key === ' ') { e.preventDefault(); togglePlay(); }
  else if (e.key === 'ArrowRight') { e.preventDefault(); step(1); }
  else if (e.key === 'ArrowLeft') { e.preventDefault(); step(-1); }
  else if (e.key === 'Home' && state.model) { e.preventDefault(); state.playing = false; pose(0); }
  else if (e.key === 'End' && state.model) { e.preventDefault(); state.playing = false; pose(state.anim.duration); }
});

// ---------- saving ----------
$('save').addEventListener('click', () => {
  if (!state.glb) return;
  const safe = (s) => s.replace(/[^\p{L}\p{N}_-]+/gu, '_');
  const name = `${safe(state.character.name)}_${safe(state.anim.name)}${$('root').checked ? '' : '_inplace'}${$('decode').value === 'precise' ? '_precise' : ''}.glb`;
  const url = URL.createObjectURL(new Blob([state.glb], { type: 'model/gltf-binary' }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
});

// ---------- bone picking ----------
const ray = new THREE.Raycaster();
const pointer = new THREE.Vector2();
let downAt = null;

function boneAt(ev) {
  const m = state.model;
  if (!m || !$('skeleton').checked) return null;
  const r = renderer.domElement.getBoundingClientRect();
  pointer.set(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
  ray.setFromCamera(pointer, camera);
  // Markers are small: accept the closest joint within a few pixels' worth of distance.
  let best = null;
  let bestD = Infinity;
  const p = new THREE.Vector3();
  const tol = (state.modelSize || 1) * 0.02;
  for (const mk of m.markers) {
    mk.getWorldPosition(p);
    const d = ray.ray.distanceToPoint(p);
    if (d < tol && d < bestD) { best = mk.userData.bone; bestD = d; }
  }
  return best;
}

renderer.domElement.addEventListener('pointermove', (ev) => { state.hovered = boneAt(ev); });
renderer.domElement.addEventListener('pointerdown', (ev) => { downAt = [ev.clientX, ev.clientY]; });
renderer.domElement.addEventListener('pointerup', (ev) => {
  if (!downAt || Math.hypot(ev.clientX - downAt[0], ev.clientY - downAt[1]) > 4) return;
  const b = boneAt(ev);
  state.picked = b && b !== state.picked ? b : null;
});

/** A bone's local transform in Retro's axes (glTF (x, y, z) is Retro (x, −z, y)). */
function localRetro(b) {
  const q = b.quaternion;
  const t = b.position;
  const quat = { w: q.w, x: q.x, y: -q.z, z: q.y };
  const e = new THREE.Euler().setFromQuaternion(new THREE.Quaternion(quat.x, quat.y, quat.z, quat.w), 'XYZ');
  return { quat, euler: [e.x, e.y, e.z].map(THREE.MathUtils.radToDeg), pos: [t.x, -t.z, t.y] };
}

function updateBoneInfo() {
  const b = state.picked || state.hovered;
  const m = state.model;
  if (m) {
    for (const mk of m.markers) {
      const bb = mk.userData.bone;
      mk.material.color.set(bb === state.picked ? 0xffd24a : bb === state.hovered ? 0xffffff : 0x5fb3ff);
    }
  }
  if (!b || !m) { $('bone-info').hidden = true; return; }
  const l = localRetro(b);
  const name = b.userData.name ?? b.name;
  const box = $('bone-info');
  box.replaceChildren();
  const h = document.createElement('h2');
  h.textContent = `${name} · bone ${b.userData.bone_id}${b === state.picked ? ' (pinned)' : ''}`;
  box.appendChild(h);
  const rows = [
    ['rotation (w x y z)', [l.quat.w, l.quat.x, l.quat.y, l.quat.z].map((v) => fmt(v, 5)).join(' ')],
    ['Euler XYZ (°)', l.euler.map((v) => fmt(v, 2)).join(' ')],
    ['translation', l.pos.map((v) => fmt(v, 5)).join(' ')],
  ];
  for (const [k, v] of rows) {
    const div = document.createElement('div');
    const ks = document.createElement('span');
    ks.className = 'k';
    ks.textContent = k + ': ';
    div.append(ks, document.createTextNode(v));
    box.appendChild(div);
  }
  const note = document.createElement('div');
  note.className = 'k';
  note.textContent = 'local, Retro axes (Z up)';
  box.appendChild(note);
  box.hidden = false;
}

// ---------- files ----------
async function upload(files) {
  const errors = [];
  let added = 0;
  busy(1, `Reading ${files.length} file${files.length === 1 ? '' : 's'}…`);
  try {
    for (const f of files) {
      try {
        await api('api/upload?name=' + encodeURIComponent(f.name), { method: 'POST', body: f });
        added += 1;
      } catch (e) {
        errors.push('retroanim: ' + e.message);
      }
    }
  } finally {
    busy(-1);
  }
  if (errors.length) showError(errors); else $('error').hidden = true;
  if (added) await loadList();
}

$('file-input').addEventListener('change', (e) => {
  const files = [...e.target.files];
  e.target.value = '';
  if (files.length) upload(files);
});
let dragDepth = 0;
document.addEventListener('dragenter', (e) => { e.preventDefault(); dragDepth += 1; $('drop').hidden = false; });
document.addEventListener('dragleave', () => { dragDepth = Math.max(0, dragDepth - 1); if (!dragDepth) $('drop').hidden = true; });
document.addEventListener('dragover', (e) => e.preventDefault());
document.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  $('drop').hidden = true;
  const files = [...(e.dataTransfer ? e.dataTransfer.files : [])];
  if (files.length) upload(files);
});

// ---------- the loop ----------
let last = performance.now();
function frame(now) {
  const dt = Math.min(0.1, (now - last) / 1000);
  last = now;
  const a = state.anim;
  if (state.playing && state.model && a) {
    let t = state.time + dt * parseFloat($('speed').value);
    if (t > a.duration) {
      if ($('loop').checked && a.duration > 0) t %= a.duration;
      else { t = a.duration; state.playing = false; }
    }
    pose(t);
  }
  controls.update();
  updateBoneInfo();
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// ---------- test hook ----------
// For the browser test (and the curious): read-only views of the state and time control.
window.__retroanim = {
  get loaded() { return state.loaded; },
  get loading() { return state.loading; },
  get playing() { return state.playing; },
  get time() { return state.time; },
  get listed() { return state.characters.length; },
  setTime(t) { state.playing = false; pose(t); return state.time; },
  /** Pins the bone with this id (null: none), as a click on its joint does. */
  pin(id) {
    state.picked = id === null || !state.model ? null : state.model.bones.find((b) => b.userData.bone_id === id) ?? null;
    updateBoneInfo();
    return !!state.picked;
  },
  /** Every joint's world position (glTF axes) by bone id. */
  joints() {
    const out = {};
    if (!state.model) return out;
    state.model.scene.updateMatrixWorld(true);
    const p = new THREE.Vector3();
    for (const b of state.model.bones) out[b.userData.bone_id] = b.getWorldPosition(p).toArray();
    return out;
  },
};

loadList();
