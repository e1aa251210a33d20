// soller studio: the page. It holds no figure of its own: every number shown is read from
// the server's answers (/api/evaluate, /api/preview, /api/psf, the jobs' files).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const token = new URLSearchParams(location.hash.slice(1)).get('token');
const authHeaders = token ? { Authorization: `Bearer ${token}` } : {};
const $ = (sel) => document.querySelector(sel);
const form = $('#design-form');
const SVG = 'http://www.w3.org/2000/svg';

// ---------- the API ----------
async function post(path, body, signal) {
  const r = await fetch(path, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', ...authHeaders },
    body: JSON.stringify(body),
    signal,
  });
  return r;
}
async function errorOf(r) {
  try { return (await r.json()).error; } catch { return `HTTP ${r.status}`; }
}

// ---------- the form, built from the design file's JSON Schema ----------
const UNITS = {
  PositiveLength: 'length: nm, um, mm, cm, m',
  SignedLength: 'signed length: nm … m',
  Angle: 'angle: deg, rad, mrad',
  Ratio: 'ratio (plain)',
  Attenuation: 'per length: /mm, /cm, /m',
};
let schema = null;
function deref(node) {
  let unit = null;
  for (let i = 0; i < 10 && node; i++) {
    if (node.$ref) {
      const name = node.$ref.split('/').pop();
      if (UNITS[name]) unit = UNITS[name];
      node = { ...schema.$defs[name], description: node.description || schema.$defs[name].description };
    } else if (node.anyOf) {
      const branches = node.anyOf.filter((b) => b.type !== 'null');
      if (branches.length !== 1) break;
      node = { ...branches[0], description: node.description || branches[0].description };
    } else break;
  }
  return { node, unit };
}
function types(node) {
  return Array.isArray(node.type) ? node.type : node.type ? [node.type] : [];
}
function addField(container, path, node, unit) {
  const row = document.createElement('div');
  row.className = 'field';
  const id = `f-${path.replace(/[^A-Za-z0-9]/g, '-')}`;
  const label = document.createElement('label');
  label.htmlFor = id;
  label.textContent = path;
  let control;
  let kind = 'text';
  const t = types(node);
  const consts = (node.oneOf || []).filter((b) => b.const !== undefined).map((b) => b.const);
  const choices = node.enum || (consts.length && consts.length === (node.oneOf || []).length ? consts : null);
  if (choices) {
    control = document.createElement('select');
    for (const c of ['', ...choices]) {
      const o = document.createElement('option');
      o.value = c; o.textContent = c === '' ? '(default)' : c;
      control.append(o);
    }
  } else if (t.includes('boolean')) {
    control = document.createElement('select');
    for (const c of ['', 'true', 'false']) {
      const o = document.createElement('option');
      o.value = c; o.textContent = c === '' ? '(default)' : c;
      control.append(o);
    }
    kind = 'boolean';
  } else if (t.includes('array')) {
    const items = deref(node.items || {});
    if (types(items.node).includes('object') || items.node.properties) {
      control = document.createElement('textarea');
      control.rows = 3;
      kind = 'json';
      unit = 'JSON list';
    } else {
      control = document.createElement('input');
      kind = 'list';
      unit = `comma-separated; ${items.unit || 'values'}`;
    }
  } else if (t.includes('integer') || (t.includes('number') && !t.includes('string'))) {
    control = document.createElement('input');
    control.inputMode = 'decimal';
    kind = 'number';
    unit = unit || 'number (plain)';
  } else if (t.includes('object') && !node.properties) {
    control = document.createElement('textarea');
    control.rows = 2; kind = 'json'; unit = 'JSON object';
  } else {
    control = document.createElement('input');
  }
  control.id = id;
  control.name = path;
  control.dataset.kind = kind;
  if (node.description) control.title = node.description;
  const unitSpan = document.createElement('span');
  unitSpan.className = 'unit';
  unitSpan.textContent = unit ? `(${unit})` : '';
  label.append(' ', unitSpan);
  const err = document.createElement('span');
  err.className = 'error';
  err.id = `${id}-error`;
  err.dataset.errorFor = path;
  err.setAttribute('aria-live', 'polite');
  control.setAttribute('aria-describedby', err.id);
  row.append(label, control, err);
  container.append(row);
}
function buildForm(node, path, container) {
  const { node: n, unit } = deref(node);
  if (path === 'derived') return; // written by soller, ignored when read
  const objectBranches = (n.oneOf || []).filter((b) => b.properties);
  if (objectBranches.length) {
    const fs = document.createElement('fieldset');
    const lg = document.createElement('legend');
    lg.textContent = `${path} (one of: ${objectBranches.map((b) => Object.keys(b.properties)[0]).join(', ')})`;
    fs.append(lg);
    for (const b of objectBranches) for (const [k, v] of Object.entries(b.properties)) buildForm(v, `${path}.${k}`, fs);
    container.append(fs);
  } else if (n.properties) {
    const fs = document.createElement('fieldset');
    if (path) {
      const lg = document.createElement('legend');
      lg.textContent = path;
      fs.append(lg);
    }
    for (const [k, v] of Object.entries(n.properties)) buildForm(v, path ? `${path}.${k}` : k, fs);
    container.append(fs);
  } else {
    addField(container, path, n, unit);
  }
}
function getPath(obj, path) {
  return path.split('.').reduce((o, k) => (o == null ? undefined : o[k]), obj);
}
function setPath(obj, path, value) {
  const keys = path.split('.');
  let o = obj;
  for (const k of keys.slice(0, -1)) o = o[k] ??= {};
  o[keys.at(-1)] = value;
}
function fillForm(design) {
  for (const el of form.elements) {
    if (!el.name) continue;
    const v = getPath(design, el.name);
    if (v == null) el.value = '';
    else if (el.dataset.kind === 'list' && Array.isArray(v)) el.value = v.join(', ');
    else if (typeof v === 'object') el.value = JSON.stringify(v);
    else el.value = String(v);
  }
}
// The design the form describes; `null` and an error on the field when one cannot be read.
function readForm() {
  const d = {};
  for (const el of form.elements) {
    if (!el.name) continue;
    const raw = el.value.trim();
    if (raw === '') continue;
    let v = raw;
    if (el.dataset.kind === 'number') v = Number(raw);
    else if (el.dataset.kind === 'boolean') v = raw === 'true';
    else if (el.dataset.kind === 'list') v = raw.split(',').map((s) => s.trim()).filter((s) => s);
    else if (el.dataset.kind === 'json') {
      try { v = JSON.parse(raw); } catch (e) { showError(`${el.name}: not JSON (${e.message})`); return null; }
    }
    if (el.dataset.kind === 'number' && !Number.isFinite(v)) v = raw; // the server names it
    setPath(d, el.name, v);
  }
  return d;
}
function clearErrors() {
  for (const e of form.querySelectorAll('.error')) e.textContent = '';
  for (const f of form.querySelectorAll('.field.invalid')) f.classList.remove('invalid');
  $('#form-error').textContent = '';
}
// Shows a one-line error next to the field it names (the longest field name it contains),
// or above the form when it names none.
function showError(message) {
  clearErrors();
  let best = null;
  for (const el of form.elements) {
    if (el.name && message.includes(el.name) && (!best || el.name.length > best.name.length)) best = el;
  }
  if (!best) {
    const m = message.match(/^design: ([a-z_.]+)/);
    if (m) best = [...form.elements].find((el) => el.name && el.name.startsWith(m[1]));
  }
  if (best) {
    const span = form.querySelector(`[data-error-for="${best.name}"]`);
    span.textContent = message;
    best.closest('.field').classList.add('invalid');
  } else {
    $('#form-error').textContent = message;
  }
}

// ---------- figures ----------
function fmt(v, digits = 4) {
  return Number.isFinite(v) ? Number(v.toPrecision(digits)).toString() : String(v);
}
function figure(dl, label, quantity, value, shown, extra = {}) {
  const dt = document.createElement('dt');
  dt.textContent = label;
  const dd = document.createElement('dd');
  dd.dataset.quantity = quantity;
  dd.dataset.value = String(value);
  for (const [k, v] of Object.entries(extra)) dd.dataset[k] = v;
  dd.textContent = shown;
  dl.append(dt, dd);
}
let lastEvaluation = null;
function showEvaluation(ev) {
  lastEvaluation = ev;
  const o = ev.optics;
  $('#design-name').textContent = ev.name;
  $('#sentence').textContent = ev.sentence;
  const dl = $('#figures');
  dl.replaceChildren();
  figure(dl, 'α (Eq. 1)', 'alpha', o.alpha_deg, `${fmt(o.alpha_deg)}°`, { unit: 'deg' });
  figure(dl, 'FOV', 'fov', o.fov_deg, `${fmt(o.fov_deg)}°`, { unit: 'deg' });
  figure(dl, 'L (Eq. 6)', 'light_gathering', o.light_gathering, fmt(o.light_gathering), { unit: 'plain' });
  for (const b of o.blur) {
    figure(dl, `blur b at d = ${fmt(b.distance_mm)} mm (Eq. 3)`, 'blur', b.diameter_mm, `${fmt(b.diameter_mm)} mm`, { unit: 'mm', distanceMm: String(b.distance_mm) });
  }
  const order = ['geometric', 'transition', 'wave'];
  const regimes = o.wave.map((w) => w.regime);
  const worst = regimes.reduce((a, r) => (order.indexOf(r) > order.indexOf(a) ? r : a), regimes[0] || 'geometric');
  figure(dl, 'wave regime', 'wave_regime', worst,
    o.wave.map((w) => `${fmt(w.wavelength_nm)} nm: ${w.regime} (N_F = ${fmt(w.fresnel_number, 3)})`).join('; '), { unit: 'plain' });
  figure(dl, 'collimation', 'collimation', ev.verdicts.collimation, ev.verdicts.collimation, { unit: 'plain' });
  const tbody = $('#fabrication tbody');
  tbody.replaceChildren();
  for (const p of ev.verdicts.processes) {
    const full = ev.assessment.fabrication.processes.find((q) => q.process === p.process);
    const check = full && full.checks.find((c) => c.id === p.binding);
    const tr = document.createElement('tr');
    tr.dataset.process = p.process;
    const cells = [
      [p.process + (p.selected ? ' (the design’s)' : ''), {}],
      [p.pass ? 'pass' : 'fail', { quantity: `fabrication.${p.process}`, value: p.pass ? 'pass' : 'fail', unit: 'plain' }],
      [check ? check.message : p.binding, { binding: p.binding, field: p.binding_field }],
      [fmt(p.margin, 3), { quantity: `fabrication.${p.process}.margin`, value: String(p.margin), unit: 'plain' }],
    ];
    for (const [text, data] of cells) {
      const td = document.createElement('td');
      td.textContent = text;
      Object.assign(td.dataset, data);
      tr.append(td);
    }
    tr.children[1].className = p.pass ? 'pass' : 'fail';
    tbody.append(tr);
  }
  const ul = $('#warnings');
  ul.replaceChildren(...ev.warnings.map((w) => Object.assign(document.createElement('li'), { textContent: `warning: ${w}` })));
  drawSection(o.inputs);
}
function drawSection(i) {
  // A section through one row of holes: walls g wide, H high, every pitch w (the inputs the
  // evaluation used), five cells and the scale in mm.
  const svg = $('#cross-section');
  svg.replaceChildren();
  const W = 360, Hpx = 180, cells = 5;
  const span = cells * i.pitch_mm + i.wall_mm;
  const s = Math.min((W - 20) / span, (Hpx - 40) / i.height_mm);
  for (let k = 0; k <= cells; k++) {
    const r = document.createElementNS(SVG, 'rect');
    r.setAttribute('x', 10 + k * i.pitch_mm * s);
    r.setAttribute('y', 10);
    r.setAttribute('width', Math.max(1, i.wall_mm * s));
    r.setAttribute('height', i.height_mm * s);
    r.setAttribute('fill', '#333');
    svg.append(r);
  }
  const t = document.createElementNS(SVG, 'text');
  t.setAttribute('x', 10); t.setAttribute('y', Hpx - 8); t.setAttribute('font-size', 12);
  t.textContent = `H = ${fmt(i.height_mm)} mm, w = ${fmt(i.pitch_mm)} mm, g = ${fmt(i.wall_mm)} mm, a = ${fmt(i.hole_mm)} mm`;
  svg.append(t);
}

// ---------- live evaluation ----------
let evalSeq = 0;
let slowTimer = null;
async function evaluateNow() {
  const design = readForm();
  if (!design) return;
  const seq = ++evalSeq;
  const t0 = performance.now();
  const r = await post('/api/evaluate', { design });
  if (seq !== evalSeq) return; // a newer edit answered or will answer
  if (!r.ok) { showError(await errorOf(r)); return; }
  clearErrors();
  showEvaluation(await r.json());
  // From the edit to the figures on the page, for the browser test and the README.
  document.body.dataset.updateMs = (performance.now() - t0).toFixed(1);
  clearTimeout(slowTimer);
  slowTimer = setTimeout(() => { preview(design, seq); psf(design, seq); }, 300);
}

// ---------- the 3D view ----------
const canvas = $('#view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setClearColor(0xffffff);
renderer.localClippingEnabled = true;
const scene = new THREE.Scene();
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, 2, 1.5);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(35, canvas.width / canvas.height, 0.01, 1e5);
const controls = new OrbitControls(camera, canvas);
controls.addEventListener('change', render);
const clip = new THREE.Plane(new THREE.Vector3(-1, 0, 0), 0);
let model = null;
let box = null;
window.studioFrames = 0;
function render() {
  renderer.render(scene, camera);
  window.studioFrames += 1;
}
function applySection() {
  if (!box) return;
  const f = Number($('#section').value) / 100;
  clip.constant = box.min.x + (box.max.x - box.min.x) * f + 1e-6;
  render();
}
$('#section').addEventListener('input', applySection);
canvas.addEventListener('keydown', (e) => {
  const step = { ArrowLeft: -0.1, ArrowRight: 0.1 }[e.key];
  const tilt = { ArrowUp: -0.1, ArrowDown: 0.1 }[e.key];
  if (step === undefined && tilt === undefined) return;
  e.preventDefault();
  const off = camera.position.clone().sub(controls.target);
  const sph = new THREE.Spherical().setFromVector3(off);
  sph.theta += step || 0;
  sph.phi = Math.min(Math.PI - 0.05, Math.max(0.05, sph.phi + (tilt || 0)));
  camera.position.copy(controls.target).add(new THREE.Vector3().setFromSpherical(sph));
  camera.lookAt(controls.target);
  render();
});
const loader = new GLTFLoader();
async function preview(design, seq) {
  const r = await post('/api/preview', { design });
  if (seq !== evalSeq) return;
  if (!r.ok) { $('#preview-note').textContent = await errorOf(r); return; }
  $('#preview-note').textContent = r.headers.get('X-Soller-Note') || '';
  $('#preview-note').dataset.preview = r.headers.get('X-Soller-Preview') || '';
  const buf = await r.arrayBuffer();
  loader.parse(buf, '', (gltf) => {
    if (seq !== evalSeq) return;
    if (model) { scene.remove(model); model.traverse((o) => { if (o.geometry) o.geometry.dispose(); }); }
    model = gltf.scene;
    model.traverse((o) => {
      if (o.isMesh) {
        o.material = new THREE.MeshStandardMaterial({ color: 0x4a6fa5, metalness: 0.1, roughness: 0.7, flatShading: true, side: THREE.DoubleSide, clippingPlanes: [clip] });
      }
    });
    scene.add(model);
    const first = box === null;
    box = new THREE.Box3().setFromObject(model);
    if (first) {
      const size = box.getSize(new THREE.Vector3()).length();
      const c = box.getCenter(new THREE.Vector3());
      controls.target.copy(c);
      camera.position.copy(c).add(new THREE.Vector3(0.6, 0.8, 0.9).multiplyScalar(size));
      camera.near = size / 1000; camera.far = size * 100;
      camera.updateProjectionMatrix();
      controls.update();
    }
    canvas.dataset.loaded = String(++previewCount);
    applySection();
  }, (e) => { $('#preview-note').textContent = `preview: ${e.message || e}`; });
}
let previewCount = 0;

// ---------- the PSF ----------
async function psf(design, seq) {
  const r = await post('/api/psf', { design });
  if (seq !== evalSeq) return;
  if (!r.ok) { $('#psf-caption').textContent = await errorOf(r); return; }
  const p = await r.json();
  $('#psf').src = `data:image/png;base64,${p.png_base64}`;
  const s = p.stats;
  $('#psf-caption').textContent = `at d = ${fmt(s.distance_mm)} mm, window ${fmt(s.window_mm)} mm`;
  const dl = $('#psf-stats');
  dl.replaceChildren();
  figure(dl, 'support x', 'psf.support_x', s.support_x_mm, `${fmt(s.support_x_mm)} mm`, { unit: 'mm' });
  figure(dl, 'transmitted (x)', 'psf.transmitted_fraction_x', s.transmitted_fraction_x, fmt(s.transmitted_fraction_x), { unit: 'plain' });
}

// ---------- jobs ----------
let currentJob = null;
async function readEvents(id, onStatus) {
  // Server-sent events read with fetch, so that the bearer token goes along.
  const r = await fetch(`/api/jobs/${id}/events`, { headers: authHeaders });
  const reader = r.body.getReader();
  const dec = new TextDecoder();
  let buf = '';
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buf += dec.decode(value, { stream: true });
    let cut;
    while ((cut = buf.indexOf('\n\n')) >= 0) {
      const block = buf.slice(0, cut);
      buf = buf.slice(cut + 2);
      const data = block.split('\n').filter((l) => l.startsWith('data:')).map((l) => l.slice(5).trimStart()).join('\n');
      if (data) onStatus(JSON.parse(data));
    }
  }
}
function showJob(s) {
  const bar = $('#job-progress');
  if (s.state === 'running') {
    bar.removeAttribute('value');
  } else {
    bar.value = 1;
  }
  bar.dataset.state = s.state;
  const last = s.stages.at(-1);
  $('#job-status').textContent = `job ${s.id} (${s.kind}): ${s.state}${last && s.state === 'running' ? ` — ${last}` : ''}${s.error ? `: ${s.error}` : ''}`;
  $('#job-status').dataset.state = s.state;
  const ul = $('#job-files');
  ul.replaceChildren();
  for (const f of s.files) {
    const a = document.createElement('a');
    a.href = `/api/jobs/${s.id}/files/${f.split('/').map(encodeURIComponent).join('/')}`;
    a.dataset.file = f;
    a.download = f.split('/').pop();
    a.textContent = f;
    const li = document.createElement('li');
    li.append(a);
    ul.append(li);
  }
  $('#cancel-job').disabled = s.state !== 'running';
  if (s.state === 'done' && s.kind === 'explore') loadExplore(s.id);
}
async function startJob(kind) {
  const design = readForm();
  if (!design) return;
  const options = kind === 'explore' ? { vary: [$('#explore-vary').value] } : {};
  const r = await post('/api/jobs', { kind, design, options });
  if (!r.ok) { $('#job-status').textContent = `${kind}: ${await errorOf(r)}`; return; }
  const { id } = await r.json();
  currentJob = id;
  readEvents(id, showJob).catch((e) => { $('#job-status').textContent = `job ${id}: ${e.message}`; });
}
for (const b of document.querySelectorAll('[data-action]')) b.addEventListener('click', () => startJob(b.dataset.action));
$('#cancel-job').addEventListener('click', async () => {
  if (!currentJob) return;
  const r = await fetch(`/api/jobs/${currentJob}`, { method: 'DELETE', headers: authHeaders });
  if (r.ok) showJob(await r.json());
});

// ---------- explore: the Pareto scatter ----------
async function loadExplore(id) {
  const r = await fetch(`/api/jobs/${id}/files/explore.json`, { headers: authHeaders });
  if (!r.ok) return;
  const ex = await r.json();
  const d = ex.pareto_distance_mm;
  const pts = ex.rows.map((row) => ({ row, blur: (row.blur.find((b) => b.distance_mm === d) || row.blur[0]).diameter_mm, L: row.light_gathering }));
  const svg = $('#pareto');
  svg.replaceChildren();
  const W = 520, H = 300, m = 45;
  const xs = pts.map((p) => p.blur), ys = pts.map((p) => p.L);
  const [x0, x1] = [Math.min(...xs), Math.max(...xs)], [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  const sx = (v) => m + ((v - x0) / (x1 - x0 || 1)) * (W - 2 * m);
  const sy = (v) => H - m - ((v - y0) / (y1 - y0 || 1)) * (H - 2 * m);
  const label = (x, y, text) => { const t = document.createElementNS(SVG, 'text'); t.setAttribute('x', x); t.setAttribute('y', y); t.setAttribute('font-size', 12); t.textContent = text; svg.append(t); };
  label(m, H - 10, `blur b at d = ${fmt(d)} mm (mm): ${fmt(x0)} … ${fmt(x1)}`);
  label(5, 15, `L: ${fmt(y0)} … ${fmt(y1)}`);
  for (const p of pts) {
    const c = document.createElementNS(SVG, 'circle');
    c.setAttribute('cx', sx(p.blur)); c.setAttribute('cy', sy(p.L)); c.setAttribute('r', 6);
    c.setAttribute('fill', p.row.pareto ? '#1769aa' : 'none');
    c.setAttribute('stroke', '#1769aa');
    c.setAttribute('tabindex', '0');
    c.setAttribute('role', 'button');
    c.dataset.index = p.row.index;
    c.setAttribute('aria-label', `H ${fmt(p.row.height_mm)} mm, w ${fmt(p.row.pitch_mm)} mm, g ${fmt(p.row.wall_mm)} mm: L ${fmt(p.L)}, blur ${fmt(p.blur)} mm`);
    const title = document.createElementNS(SVG, 'title');
    title.textContent = c.getAttribute('aria-label');
    c.append(title);
    const load = () => loadPoint(p.row);
    c.addEventListener('click', load);
    c.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); load(); } });
    svg.append(c);
  }
}
function loadPoint(row) {
  // The point's three dimensions replace the design's; α follows from them (Eq. 1).
  const set = (name, v) => { const el = form.elements.namedItem(name); if (el) el.value = v; };
  set('collimator.alpha', '');
  set('collimator.height', `${row.height_mm} mm`);
  set('collimator.pitch', `${row.pitch_mm} mm`);
  set('collimator.wall', `${row.wall_mm} mm`);
  evaluateNow();
}

// ---------- load and save ----------
$('#save-design').addEventListener('click', () => {
  const design = readForm();
  if (!design) return;
  const blob = new Blob([JSON.stringify(design, null, 2) + '\n'], { type: 'application/json' });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = `${design.name || 'design'}.json`;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
});
$('#load-file').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try { fillForm(JSON.parse(await f.text())); evaluateNow(); } catch (err) { showError(`${f.name}: not JSON (${err.message})`); }
});

// ---------- start ----------
async function start() {
  schema = await (await fetch('/api/schema', { headers: authHeaders })).json();
  buildForm(schema, '', form);
  const design = await (await fetch('/api/design', { headers: authHeaders })).json();
  fillForm(design);
  form.addEventListener('input', evaluateNow);
  await evaluateNow();
  document.body.dataset.ready = 'true';
}
start().catch((e) => { $('#form-error').textContent = `studio: ${e.message}`; });
