// The page: state from the server, the view, the strokes, the panel, keys, files.
import * as api from './api.js';
import { Viewer } from './viewer.js';
import { StrokeInput } from './strokes.js';
import { Panel } from './panel.js';

const $ = (id) => document.getElementById(id);
const view = $('view');
const viewer = new Viewer(view);

let state = null;         // GET /api/state
let labels = null;        // Int32Array per triangle
let pendingMask = null;   // Uint8Array per triangle, or null
let pendingView = null;   // {position, target} of the view the pending cut's first stroke was drawn in
let meshKey = null;       // which mesh the view holds
let segmentation = null;  // which labels the view holds
let lastError = null;
let lastRoundTrip = null; // ms from sending a cut to showing it
let busy = 0;
let queue = Promise.resolve();

function showError(message) {
  lastError = message;
  $('error-text').textContent = message;
  $('error').hidden = false;
  clearTimeout(showError.timer);
  showError.timer = setTimeout(() => { $('error').hidden = true; }, 10000);
}
$('error-close').onclick = () => { $('error').hidden = true; };

// Runs actions one after another (the server serializes too); errors go to the banner.
function run(action) {
  busy += 1;
  const p = queue.then(action).catch((e) => {
    showError(e.message);
    if (state) panel.update(state);  // back to what the server holds (e.g. the isoline slider)
  }).finally(() => { busy -= 1; });
  queue = p;
  return p;
}

function cameraEquals(a, b) {
  return a && b && a.width === b.width && a.height === b.height &&
    a.view.every((v, i) => Math.abs(v - b.view[i]) < 1e-9) && a.projection.every((v, i) => Math.abs(v - b.projection[i]) < 1e-9);
}

async function apply(newState) {
  state = newState;
  const key = `${state.mesh.source}|${state.mesh.vertices}|${state.mesh.triangles}`;
  if (key !== meshKey) {
    viewer.setMesh(await api.getBinary('/api/mesh.bin'));
    meshKey = key;
    segmentation = null;
    pendingView = null;
  }
  const visible = state.parts.map((p) => p.visible);
  if (state.segmentation !== segmentation) {
    labels = new Int32Array(await api.getBinary('/api/labels.bin'));
    viewer.setParts(await api.getBinary('/api/parts.bin'), visible);
    segmentation = state.segmentation;
  } else viewer.setVisible(visible);
  pendingMask = state.pending ? new Uint8Array(await api.getBinary('/api/pending.bin')) : null;
  viewer.setPending(state.pending ? state.pending.segment : null, labels, pendingMask);
  viewer.setCut(state.pending ? state.pending.cut : null);
  if (state.pending) {
    if (!pendingView) { viewer.setCamera(state.pending.spec.camera); rememberView(); }
    showStrokesInView();
  } else {
    pendingView = null;
    strokes.setStrokes([]);
  }
  panel.update(state);
}

// The camera each stroke of a cut spec was drawn in (FORMATS.md plus our stroke_cameras).
function strokeCamera(spec, i) {
  return (spec.stroke_cameras && spec.stroke_cameras[i]) || spec.camera;
}

// Only the pending strokes drawn in the current view can be shown where they were drawn.
function showStrokesInView() {
  const spec = state && state.pending && state.pending.spec;
  if (!spec) return;
  const here = viewer.getCamera();
  strokes.setStrokes(spec.strokes.filter((_, i) => cameraEquals(strokeCamera(spec, i), here)));
  strokes.show();
}

function rememberView() {
  pendingView = { position: viewer.camera.position.clone(), target: viewer.controls.target.clone() };
}

async function refresh() { await apply((await api.getJson('/api/state')).state); }

async function act(path, body) {
  const answer = await api.post(path, body);
  await apply(answer.state);
  return answer;
}

// The pending cut with `change` applied (more strokes, flip, isoline).
async function cut(change) {
  const spec = state.pending ? structuredClone(state.pending.spec) : { camera: viewer.getCamera(), strokes: [] };
  change(spec);
  const t0 = performance.now();
  const answer = await act('/api/cut', spec);
  await viewer.frame();
  lastRoundTrip = performance.now() - t0;
  panel.roundTrip(lastRoundTrip);
  panel.update(state);  // with this cut's round trip
  return answer;
}

// A refining stroke may be drawn in any view (turn the model to fix the cut behind the
// part): each stroke keeps the camera it was drawn in (stroke_cameras), and the core turns
// a stroke drawn the other way round.
const strokes = new StrokeInput(view, $('strokes'), viewer.controls, (stroke) => run(async () => {
  const here = viewer.getCamera();
  try {
    await cut((spec) => {
      if (spec.strokes.length && (spec.stroke_cameras || !cameraEquals(here, spec.camera))) {
        spec.stroke_cameras = spec.strokes.map((_, i) => strokeCamera(spec, i));
        spec.stroke_cameras.push(here);
      }
      spec.strokes.push(stroke);
      spec.isoline = undefined;
      delete spec.isoline;
    });
  } finally {
    if (state.pending) showStrokesInView(); else strokes.setStrokes([]);
  }
}), () => {
  if (!state || !state.pending) rememberView();
});
viewer.controls.addEventListener('change', () => {
  if (state && state.pending) showStrokesInView();
});

const actions = {
  accept: () => run(() => act('/api/accept')),
  discard: () => run(() => act('/api/discard')),
  flip: () => run(() => cut((spec) => { spec.flip = !spec.flip; })),
  isoline: (k) => run(() => cut((spec) => { spec.isoline = k; })),
  stepIsoline: (step) => {
    if (!state || !state.pending) return;
    const valid = state.pending.isolines.filter((c) => c.valid).map((c) => c.index);
    const i = valid.indexOf(state.pending.chosen) + step;
    if (i >= 0 && i < valid.length) actions.isoline(valid[i]);
  },
  undo: () => run(() => act('/api/undo')),
  redo: () => run(() => act('/api/redo')),
  clear: () => run(() => act('/api/clear')),
  rename: (label, name) => run(() => act('/api/part', { label, name })),
  setVisible: (label, visible) => run(() => act('/api/part', { label, visible })),
  remove: (label) => run(() => act('/api/delete', { label })),
  exportPart: (label, format) => download(`/api/export/part?label=${label}&format=${format}&cap=${$('cap').checked ? 1 : 0}`),
  exportAll: (format) => { for (const p of state.parts) actions.exportPart(p.label, format); },
};
const panel = new Panel(actions);

function download(href) {
  const a = document.createElement('a');
  a.href = href;
  a.download = '';
  document.body.append(a);
  a.click();
  a.remove();
}

document.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type === 'text') return;
  const key = e.key.toLowerCase();
  if ((e.ctrlKey || e.metaKey) && key === 'z') { e.preventDefault(); (e.shiftKey ? actions.redo : actions.undo)(); return; }
  if ((e.ctrlKey || e.metaKey) && key === 'y') { e.preventDefault(); actions.redo(); return; }
  if (e.ctrlKey || e.metaKey || e.altKey) return;
  if (!state || !state.pending) return;
  if (e.key === 'Enter') { e.preventDefault(); actions.accept(); }
  else if (e.key === 'Escape') actions.discard();
  else if (key === 'f') actions.flip();
  else if (e.key === '[') actions.stepIsoline(-1);
  else if (e.key === ']') actions.stepIsoline(1);
});

// Opening files: meshes upload to the server (with progress), sessions replay there.
async function openFile(file) {
  const ext = file.name.split('.').pop().toLowerCase();
  if (ext === 'json') {
    const text = await file.text();
    await act('/api/session', text);
    return;
  }
  const progress = $('progress');
  progress.hidden = false;
  const show = (text, f) => { $('progress-text').textContent = text; $('progress-bar').style.width = `${Math.round(100 * f)}%`; };
  show(`uploading ${file.name}`, 0);
  let uploaded = false;
  const poll = setInterval(async () => {
    if (!uploaded) return;
    try {
      const p = await api.getJson('/api/progress');
      if (p.busy) show(`${file.name}: ${p.stage}`, p.fraction);
    } catch (_) { /* keep polling */ }
  }, 200);
  try {
    await api.upload(`/api/open?name=${encodeURIComponent(file.name)}`, file, (f) => {
      show(`uploading ${file.name}`, 0.1 * f);
      if (f >= 1) uploaded = true;
    });
    show(`${file.name}: showing`, 1);
    await refresh();
  } finally {
    clearInterval(poll);
    progress.hidden = true;
  }
}
for (const id of ['open-mesh', 'open-session']) {
  $(id).addEventListener('change', (e) => {
    const file = e.target.files[0];
    e.target.value = '';
    if (file) run(() => openFile(file));
  });
}
let dragDepth = 0;
window.addEventListener('dragenter', (e) => { e.preventDefault(); dragDepth += 1; $('drop').hidden = false; });
window.addEventListener('dragleave', () => { dragDepth -= 1; if (dragDepth <= 0) { dragDepth = 0; $('drop').hidden = true; } });
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  $('drop').hidden = true;
  const file = e.dataTransfer.files[0];
  if (file) run(() => openFile(file));
});

// For tests and scripts.
window.icutter = {
  getCamera: () => viewer.getCamera(),
  resetView: () => { viewer.fit(); strokes.hide(); },
  setCamera: (camera) => { viewer.setCamera(camera); if (state && state.pending) showStrokesInView(); else strokes.hide(); },
  getState: () => state && {
    revision: state.revision,
    mesh: state.mesh,
    parts: state.parts.map((p) => ({ ...p })),
    pending: state.pending && {
      strokes: state.pending.spec.strokes.length,
      // Views the strokes were drawn in, and the strokes the core turned round.
      views: new Set(state.pending.spec.strokes.map((_, i) =>
        JSON.stringify(strokeCamera(state.pending.spec, i).view.map((v) => v.toFixed(9))))).size,
      turned: state.pending.turned_strokes.slice(),
      flip: state.pending.flip,
      isoline: state.pending.chosen,
      field: state.pending.field,
      triangles: state.pending.triangles,
      area: state.pending.area,
      segment: state.pending.segment,
      timings_ms: state.pending.timings_ms,
    },
    canUndo: state.can_undo,
    canRedo: state.can_redo,
  },
  // Triangles (of the loaded mesh) in the pending part, and the label of each triangle.
  pendingTriangles: () => pendingMask ? Array.from(pendingMask.keys()).filter((t) => pendingMask[t]) : [],
  triangleLabels: () => (labels ? Array.from(labels) : []),
  lastError: () => lastError,
  lastRoundTripMs: () => lastRoundTrip,
  idle: async () => { while (busy) await queue; },
};

run(refresh);
