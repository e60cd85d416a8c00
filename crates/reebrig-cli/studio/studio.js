// The studio page: opens a mesh, rigs it through the server's API with the
// options of the sliders and selectors, shows it (view.js), and lets the
// user pick limb tips and the head, colour the mesh, pose it, download it.
import { View, ramp } from './view.js';

const $ = (id) => document.getElementById(id);
const state = {
  id: null, name: null, rig: null, seq: 0,
  tips: [],        // vertex ids set by the user (empty: automatic)
  found: [],       // the feature points the pipeline found
  head: null,      // vertex id set by the user (null: automatic)
  field: null,     // Float32Array per vertex of the last rig, when fetched
  busy: false, again: false, fresh: false, started: 0,
};

const view = new View($('view'), {
  onPick: (hit) => pickVertex(hit),
  onJoint: (j) => pickJoint(j),
  onHover: (j, x, y) => hover(j, x, y),
});

// The test contract: the last rig, and a few handles on the view.
window.reebrigStudio = {
  rig: null,
  meshId: null,
  roundTrip: null,   // seconds from the option change to the new rig shown
  phases: null,      // its parts: {rig, glb, show} (the answer, the GLB, the view)
  rigs: 0,           // rigs shown so far
  view,
  options: () => rigOptions(),
};

function setStatus(text) { $('status').textContent = text; }

function showError(message) {
  setStatus(`error: ${message}`);
  $('error').textContent = message;
  $('error').hidden = false;
  $('progress').hidden = true;
}

function clearError() { $('error').hidden = true; $('error').textContent = ''; }

// The server's {"error": ...} in words, or the HTTP status.
async function failure(res, what) {
  let message = `${res.status} ${res.statusText}`;
  try { const body = await res.json(); if (body.error) message = body.error; } catch (_) { /* not JSON */ }
  return new Error(`${what}: ${message}`);
}

function rigOptions() {
  const o = {};
  if (!$('alpha-auto').checked) o.alpha = Number($('alpha').value);
  o.beta = Number($('beta').value);
  const n = Number($('subdivide').value);
  o.subdivide = n === 0 ? 'untemplated' : `joints=${n}`;
  o.template = $('template').value;
  o.names = $('names').value;
  if (state.tips.length) o.features = state.tips;
  if (state.head !== null) o.head = state.head;
  return o;
}

async function openFile(file) {
  if (!file) return;
  clearError();
  setStatus('rigging');
  $('progress').hidden = false;
  $('drop-hint').hidden = true;
  try {
    const res = await fetch(`/api/meshes?name=${encodeURIComponent(file.name)}`, { method: 'POST', body: file });
    if (!res.ok) throw await failure(res, `${file.name} was not opened`);
    const mesh = await res.json();
    Object.assign(state, { id: mesh.id, name: file.name, tips: [], head: null, found: [], fresh: true });
    window.reebrigStudio.meshId = mesh.id;
    for (const id of ['steer', 'look', 'files']) $(id).disabled = false;
    rerig();
  } catch (e) {
    showError(e.message);
  }
}

// Rigs with the current options; a change while a rig runs is rigged
// right after it (one request at a time, the last options win).
async function rerig() {
  if (!state.id) return;
  if (state.busy) { state.again = true; return; }
  state.busy = true;
  state.started = performance.now();
  setStatus('rigging');
  $('progress').hidden = false;
  clearError();
  try {
    const res = await fetch(`/api/meshes/${state.id}/rig`, {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(rigOptions()),
    });
    if (!res.ok) throw await failure(res, 'the rig failed');
    const rig = await res.json();
    const rigged = performance.now();
    const glb = await fetch(`/api/meshes/${state.id}/rig.glb`);
    if (!glb.ok) throw await failure(glb, 'the GLB could not be fetched');
    const bytes = await glb.arrayBuffer();
    const fetched = performance.now();
    await view.setRig(bytes, state.fresh);
    // Where the round trip's time goes, in seconds (for the latency measure).
    window.reebrigStudio.phases = {
      rig: (rigged - state.started) / 1000,
      glb: (fetched - rigged) / 1000,
      show: (performance.now() - fetched) / 1000,
    };
    state.fresh = false;
    state.rig = rig;
    state.field = null;
    state.seq += 1;
    showRig(rig);
    const seconds = (performance.now() - state.started) / 1000;
    window.reebrigStudio.roundTrip = seconds;
    $('time').textContent = `${seconds.toFixed(2)} s (pipeline ${rig.seconds.toFixed(2)} s)`;
    setStatus('idle');
    $('progress').hidden = true;
    window.reebrigStudio.rig = rig;
    window.reebrigStudio.rigs += 1;
    fetchFound();
  } catch (e) {
    showError(e.message);
  } finally {
    state.busy = false;
    if (state.again) { state.again = false; rerig(); }
  }
}

function showRig(rig) {
  $('joint-count').textContent = String(rig.joints.length);
  const select = $('joint');
  const keep = select.value;
  select.replaceChildren(...rig.joints.map((j, i) => new Option(`${i}: ${j.name}`, String(i))));
  if (keep && Number(keep) < rig.joints.length) select.value = keep;
  const base = `/api/meshes/${state.id}`;
  const stem = (state.name || 'rig').replace(/\.[^.]*$/, '');
  for (const [id, file, name] of [
    ['download-glb', 'rig.glb', `${stem}.glb`], ['download-bvh', 'rig.bvh', `${stem}.bvh`],
    ['download-json', 'rig.json', `${stem}.json`], ['download-txt', 'rig.txt', `${stem}_rig.txt`],
  ]) {
    $(id).href = `${base}/${file}?r=${state.seq}`;
    $(id).download = name;
  }
  colour();
  markers();
}

async function fetchFound() {
  const seq = state.seq;
  const res = await fetch(`/api/meshes/${state.id}/features`);
  if (!res.ok || seq !== state.seq) return;
  state.found = (await res.json()).features;
  markers();
}

function markers() {
  const list = [];
  if (!state.tips.length) for (const v of state.found) list.push({ vertex: v, kind: 'found' });
  for (const v of state.tips) list.push({ vertex: v, kind: 'tip' });
  if (state.head !== null) list.push({ vertex: state.head, kind: 'head' });
  view.setMarkers(list);
  $('tips').textContent = state.tips.length ? state.tips.join(', ') : 'automatic';
}

// Colours the mesh by the weights of the chosen joint, by the field, or not.
async function colour() {
  const mode = $('colour').value;
  const rig = state.rig;
  if (!rig || mode === 'plain') { view.setColours(null); return; }
  const n = rig.weights.indices.length;
  const rgb = new Float32Array(n * 3);
  if (mode === 'weights') {
    const j = Number($('joint').value || 0);
    for (let v = 0; v < n; v++) {
      const ix = rig.weights.indices[v];
      const w = rig.weights.weights[v];
      let s = 0;
      for (let k = 0; k < 4; k++) if (ix[k] === j) s += w[k];
      rgb.set(ramp(s), 3 * v);
    }
  } else {
    if (!state.field) {
      const seq = state.seq;
      const res = await fetch(`/api/meshes/${state.id}/field`);
      if (!res.ok) { showError((await failure(res, 'the field could not be fetched')).message); return; }
      const field = new Float32Array(await res.arrayBuffer());
      if (seq !== state.seq) return;
      state.field = field;
    }
    let lo = Infinity; let hi = -Infinity;
    for (const x of state.field) { lo = Math.min(lo, x); hi = Math.max(hi, x); }
    const span = hi > lo ? hi - lo : 1;
    state.field.forEach((x, v) => rgb.set(ramp((x - lo) / span), 3 * v));
  }
  view.setColours(rgb);
}

function mode() { return document.querySelector('input[name=mode]:checked').value; }

// A click on the mesh: a tip set or removed, or the head set or removed.
function pickVertex({ vertex, point }) {
  const m = mode();
  if (m === 'tips') {
    if (!state.tips.length) state.tips = [...state.found];
    const near = state.tips.findIndex((v) => view.vertexWorld(v).distanceTo(point) < view.size * 0.03);
    if (near >= 0) state.tips.splice(near, 1); else state.tips.push(vertex);
    markers();
    rerig();
  } else if (m === 'head') {
    state.head = state.head !== null && view.vertexWorld(state.head).distanceTo(point) < view.size * 0.03 ? null : vertex;
    markers();
    rerig();
  }
}

function pickJoint(j) {
  if (mode() === 'pose') view.pick(view.picked === j ? null : j);
  $('joint').value = String(j);
  if ($('colour').value === 'weights') colour();
}

function hover(j, x, y) {
  const tip = $('tooltip');
  if (j === null || !state.rig) { tip.hidden = true; return; }
  tip.textContent = state.rig.joints[j].name;
  tip.style.left = `${x + 12}px`;
  tip.style.top = `${y + 8}px`;
  tip.hidden = false;
}

const hints = {
  view: 'Drag to turn the view, scroll to zoom; hover a joint for its name.',
  tips: 'Click the mesh to add a limb tip, click a tip to remove it.',
  head: 'Click the mesh to set the head, click it again to remove it.',
  pose: 'Click a joint, then drag its rotation rings to bend the mesh.',
};

// Wiring.
$('file-input').addEventListener('change', (e) => openFile(e.target.files[0]));
const viewEl = $('view');
viewEl.addEventListener('dragover', (e) => { e.preventDefault(); viewEl.classList.add('dragging'); });
viewEl.addEventListener('dragleave', () => viewEl.classList.remove('dragging'));
viewEl.addEventListener('drop', (e) => {
  e.preventDefault();
  viewEl.classList.remove('dragging');
  openFile(e.dataTransfer.files[0]);
});
$('alpha').addEventListener('input', () => {
  $('alpha-auto').checked = false;
  $('alpha-value').textContent = $('alpha').value;
  rerig();
});
$('alpha-auto').addEventListener('change', () => {
  $('alpha-value').textContent = $('alpha-auto').checked ? 'auto' : $('alpha').value;
  rerig();
});
$('beta').addEventListener('input', () => { $('beta-value').textContent = $('beta').value; rerig(); });
$('subdivide').addEventListener('input', () => {
  const n = Number($('subdivide').value);
  $('subdivide-value').textContent = n === 0 ? 'where no template' : `${n}`;
  rerig();
});
for (const id of ['template', 'names']) $(id).addEventListener('change', rerig);
$('colour').addEventListener('change', colour);
$('joint').addEventListener('change', () => {
  if (mode() === 'pose') view.pick(Number($('joint').value));
  colour();
});
for (const r of document.querySelectorAll('input[name=mode]')) {
  r.addEventListener('change', () => {
    $('hint').textContent = hints[mode()];
    if (mode() !== 'pose') view.pick(null);
  });
}
$('clear-marks').addEventListener('click', () => { state.tips = []; state.head = null; markers(); rerig(); });
$('rest').addEventListener('click', () => view.restPose());
