// The mocapreg report viewer: the mesh, the found vertices coloured by confidence, the priors,
// the markers after the fit with a line to their vertex, a table beside the view. Reads the JSON
// that mocapreg puts in <script id="report-data">; esbuild bundles this file with three.js into
// the one script the report inlines, so the page needs no network.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const COLOURS = {
  trusted: 0x2e9e44,
  flagged: 0xd93a2b,
  unrated: 0xf39c12,
  prior: 0x2f6fd6,
  fitted: 0x555555,
  truth: 0xc026d3,
};

const data = JSON.parse(document.getElementById('report-data').textContent);
const view = document.getElementById('view');
const tip = document.getElementById('tip');

function fmt(x, digits = 1) {
  return x === null || x === undefined ? '-' : Number(x).toFixed(digits);
}

function kind(m) {
  if (m.confidence === null || m.confidence === undefined) return 'unrated';
  return m.trusted ? 'trusted' : 'flagged';
}

// --- the scene ---------------------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f5f7);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
scene.add(sun);

const geometry = new THREE.BufferGeometry();
geometry.setAttribute('position',
                      new THREE.Float32BufferAttribute(data.mesh.positions, 3));
geometry.setIndex(data.mesh.faces);
geometry.computeVertexNormals();
geometry.computeBoundingBox();
const body = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
  color: 0xd9d4cc, roughness: 0.85, metalness: 0.0, transparent: true, opacity: 0.92,
  side: THREE.DoubleSide,
}));
scene.add(body);

// The up axis is the mesh's longest extent (a standing body); the camera looks at its front.
const box = geometry.boundingBox;
const size = new THREE.Vector3();
box.getSize(size);
const centre = new THREE.Vector3();
box.getCenter(centre);
const upAxis = size.x > size.y && size.x > size.z ? 'x' : size.y >= size.z ? 'y' : 'z';
const height = Math.max(size.x, size.y, size.z);
const up = new THREE.Vector3(upAxis === 'x' ? 1 : 0, upAxis === 'y' ? 1 : 0, upAxis === 'z' ? 1 : 0);
const camera = new THREE.PerspectiveCamera(35, 1, height / 100, height * 20);
camera.up.copy(up);
const front = upAxis === 'z' ? new THREE.Vector3(0, -1, 0) : new THREE.Vector3(0, 0, 1);
camera.position.copy(centre).addScaledVector(front, height * 2.2);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(centre);
controls.update();

const radius = height * 0.011;
const sphere = new THREE.SphereGeometry(1, 20, 14);
const pickable = [];
const entries = new Map();  // marker name -> {marker, found, row}

function ball(position, colour, r) {
  const mesh = new THREE.Mesh(sphere, new THREE.MeshStandardMaterial({ color: colour }));
  mesh.position.fromArray(position);
  mesh.scale.setScalar(r);
  scene.add(mesh);
  return mesh;
}

function line(a, b, colour) {
  const g = new THREE.BufferGeometry().setFromPoints([
    new THREE.Vector3().fromArray(a), new THREE.Vector3().fromArray(b)]);
  const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour }));
  scene.add(l);
  return l;
}

for (const m of data.markers) {
  const found = ball(m.position, COLOURS[kind(m)], radius);
  found.userData.marker = m;
  pickable.push(found);
  if (m.prior_position) ball(m.prior_position, COLOURS.prior, radius * 0.6);
  // The marker after the fit, with its line to the vertex (hidden where a frame has none).
  const fitted = ball(m.fitted || m.position, COLOURS.fitted, radius * 0.45);
  const fittedLine = line(m.fitted || m.position, m.position, COLOURS.fitted);
  fitted.visible = fittedLine.visible = !!m.fitted;
  if (m.truth_position && m.error_mm > 0) {
    ball(m.truth_position, COLOURS.truth, radius * 0.5);
    line(m.truth_position, m.position, COLOURS.truth);
  }
  entries.set(m.name, { marker: m, found, fitted, fittedLine });
}

// --- the table ---------------------------------------------------------------------------
const hasTruth = data.markers.some((m) => m.error_mm !== null && m.error_mm !== undefined);
const hasConfidence = data.markers.some((m) => m.confidence !== null && m.confidence !== undefined);
const columns = [
  ['marker', (m) => m.name],
  ['vertex', (m) => m.vertex],
  ['step', (m) => m.step],
];
if (hasConfidence) columns.push(['confidence', (m) => fmt(m.confidence, 2)]);
if (hasTruth) columns.push(['error mm', (m) => fmt(m.error_mm)]);
if (data.markers.some((m) => m.fit_mm !== null && m.fit_mm !== undefined))
  columns.push(['fit mm', (m) => fmt(m.fit_mm)]);

const table = document.getElementById('markers');
table.tHead.innerHTML = '<tr>' + columns.map(([h]) => `<th>${h}</th>`).join('') + '</tr>';
for (const m of data.markers) {
  const row = table.tBodies[0].insertRow();
  row.dataset.marker = m.name;
  if (kind(m) === 'flagged') row.classList.add('flagged');
  for (const [, value] of columns) row.insertCell().textContent = value(m);
  row.addEventListener('click', () => select(m.name));
  entries.get(m.name).row = row;
}

document.getElementById('title').textContent = data.title;
const trusted = data.markers.filter((m) => kind(m) === 'trusted').length;
const parts = [`${data.markers.length} markers placed`, `method ${data.method}`];
if (hasConfidence) parts.push(`${trusted} trusted`);
if (hasTruth) {
  const errors = data.markers.map((m) => m.error_mm).filter((e) => e !== null).sort((a, b) => a - b);
  const within = (mm) => Math.round((100 * errors.filter((e) => e <= mm).length) / errors.length);
  parts.push(`median error ${fmt(errors[Math.floor(errors.length / 2)])} mm`,
             `${within(20)}% within 20 mm`);
}
document.getElementById('summary').textContent = parts.join(' · ');
const legend = [['trusted', 'trusted'], ['flagged', 'not trusted'], ['unrated', 'no confidence'],
                ['prior', 'prior O_k'], ['fitted', 'marker after the fit'],
                ['truth', 'true vertex']];
document.getElementById('legend').innerHTML = legend
  .map(([k, label]) => `<span><i style="background:#${COLOURS[k].toString(16).padStart(6, '0')}"></i>${label}</span>`)
  .join('');
if (data.missing && data.missing.length)
  document.getElementById('missing').textContent = 'not placed: ' + data.missing.join(' ');

// --- the frame slider: 0 is the answer (several frames fused), k the k-th frame's own ------
const trialFrames = data.frames || [];
let frame = 0;
const confidenceColumn = columns.findIndex(([h]) => h === 'confidence');
function showFrame(k) {
  frame = Math.max(0, Math.min(k, trialFrames.length));
  for (const [name, e] of entries) {
    const p = frame === 0 ? e.marker : trialFrames[frame - 1].markers[name];
    e.found.visible = !!p;
    e.fitted.visible = e.fittedLine.visible = !!(p && p.fitted);
    if (p) {
      e.found.position.fromArray(p.position);
      const rated = { confidence: p.confidence, trusted: p.confidence >= data.trusted_confidence };
      e.found.material.color.setHex(COLOURS[kind(rated)]);
      if (p.fitted) {
        e.fitted.position.fromArray(p.fitted);
        e.fittedLine.geometry.setFromPoints([new THREE.Vector3().fromArray(p.fitted),
                                             new THREE.Vector3().fromArray(p.position)]);
      }
    }
    e.row.cells[1].textContent = p ? p.vertex : 'not placed';
    if (confidenceColumn >= 0) e.row.cells[confidenceColumn].textContent = p ? fmt(p.confidence, 2) : '-';
  }
  document.getElementById('frame-label').textContent =
    frame === 0 ? `the answer, ${trialFrames.length} frames fused` : trialFrames[frame - 1].label;
}
if (trialFrames.length > 1) {
  document.getElementById('frames').innerHTML =
    `<label>frame <input id="frame" type="range" min="0" max="${trialFrames.length}" value="0"></label> ` +
    '<span id="frame-label"></span>';
  const input = document.getElementById('frame');
  input.addEventListener('input', () => showFrame(Number(input.value)));
  showFrame(0);
}

// --- selection and hover -----------------------------------------------------------------
let selected = null;
function select(name) {
  const e = entries.get(name);
  if (!e) return false;
  if (selected) {
    const s = entries.get(selected);
    s.found.scale.setScalar(radius);
    s.row.classList.remove('selected');
  }
  selected = name;
  e.found.scale.setScalar(radius * 1.8);
  e.row.classList.add('selected');
  e.row.scrollIntoView({ block: 'nearest' });
  controls.target.copy(e.found.position);
  controls.update();
  return true;
}

function describe(m) {
  const lines = [`${m.name}  vertex ${m.vertex}  step ${m.step}`];
  if (m.confidence !== null && m.confidence !== undefined)
    lines.push(`confidence ${fmt(m.confidence, 2)} (${m.trusted ? 'trusted' : 'not trusted'})`);
  if (m.error_mm !== null && m.error_mm !== undefined) lines.push(`error ${fmt(m.error_mm)} mm`);
  return lines.join('\n');
}

const raycaster = new THREE.Raycaster();
const pointer = new THREE.Vector2();
function pick(event) {
  const r = renderer.domElement.getBoundingClientRect();
  pointer.set(((event.clientX - r.left) / r.width) * 2 - 1, -((event.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  // The body in the way hides what is behind it.
  const hit = raycaster.intersectObjects([body, ...pickable], false)[0];
  return hit && hit.object !== body ? hit.object.userData.marker : null;
}
renderer.domElement.addEventListener('pointermove', (event) => {
  const m = pick(event);
  if (!m) { tip.style.display = 'none'; return; }
  const r = view.getBoundingClientRect();
  tip.textContent = describe(m);
  tip.style.left = `${event.clientX - r.left + 12}px`;
  tip.style.top = `${event.clientY - r.top + 12}px`;
  tip.style.display = 'block';
});
renderer.domElement.addEventListener('click', (event) => {
  const m = pick(event);
  if (m) select(m.name);
});

// --- drawing -----------------------------------------------------------------------------
let frames = 0;
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = `${w}px`;
  renderer.domElement.style.height = `${h}px`;
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();
renderer.setAnimationLoop(() => {
  sun.position.copy(camera.position);
  controls.update();
  renderer.render(scene, camera);
  frames += 1;
});

// For tests and scripting: what the page shows and a way to pick a marker.
window.pgmregReport = {
  get frames() { return frames; },
  markers: data.markers.length,
  frames_in_page: trialFrames.length,
  get frame() { return frame; },
  showFrame,
  select,
  get selected() { return selected; },
  describe: (name) => (entries.has(name) ? describe(entries.get(name).marker) : null),
  // Where a marker's sphere is on the page (client pixels).
  screen(name) {
    const v = entries.get(name).found.position.clone().project(camera);
    const r = renderer.domElement.getBoundingClientRect();
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  },
};
