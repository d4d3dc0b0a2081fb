// SPDX-License-Identifier: BSD-3-Clause
//
// somkb's map page: the KB's map (mesh or merged cloud), its objects as boxes
// coloured by class, joints and opening trajectories, a time slider that
// replays the perceptions, and a query console whose answers are highlighted
// in 3-D. Everything comes from the server that serves this page (no network).
// window.somkb exposes the scene's state for the browser tests and figures.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

const PAPER_QUERY =
  "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), " +
  "rdf_has(B, knowrob:openingTrajectory, Traj), " +
  "findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), Points).";
const HIGHLIGHT = new THREE.Color(0xffd400);

const $ = (id) => document.getElementById(id);
const view = $('view');
const state = {
  marks: { module: performance.now() },  // ms since navigation: where a load's time went
  ready: false,
  firstFrameMs: null,  // the first frame with the objects issued
  firstFrameDrawnMs: undefined,  // and drawn by the GPU (whenDrawn)
  objects: new Map(),  // IRI -> {data, matrix, visible, colour, label, slab}
  highlighted: new Set(),
  times: [],
  time: null,          // null: now
  frames: 0,
  mapFile: null,
  mapFrameMs: null,    // the first frame with the mesh or cloud in it
  errors: [],
  textures: [],        // each glTF texture's size in its file and as drawn
};

// --------------------------------------------------------------- scene

// No MSAA: on a machine without a GPU (SwiftShader) it multiplies the
// cost of every frame; the boxes' edges are lines anyway.
const early = window.somkbPrefetch || {};
if (early.contextMs) state.marks.context = early.contextMs;
const canvas = early.gl ? early.canvas : document.createElement('canvas');
const gl = early.gl || canvas.getContext('webgl2', { antialias: false, stencil: false, powerPreference: 'high-performance' });
// three.js enables every extension it might use as it starts (float colour
// buffers and filtering, clip distances, multisampled textures) and
// anisotropic filtering at the first texture. The page uses none of them;
// in Chrome enabling one is two synchronous round trips to the GPU process
// (a chromium trace of a load here: four such pairs, 0.6-1.6 s each on
// SwiftShader at load 20, the page's script waiting), so three.js is told
// they are missing.
const UNUSED_EXTENSIONS = new Set(['EXT_color_buffer_float', 'WEBGL_clip_cull_distance', 'OES_texture_float_linear',
  'EXT_color_buffer_half_float', 'WEBGL_multisampled_render_to_texture', 'WEBGL_render_shared_exponent',
  'EXT_texture_filter_anisotropic', 'MOZ_EXT_texture_filter_anisotropic', 'WEBKIT_EXT_texture_filter_anisotropic']);
const getExtension = gl.getExtension.bind(gl);
gl.getExtension = (name) => (UNUSED_EXTENSIONS.has(name) ? null : getExtension(name));
const renderer = new THREE.WebGLRenderer({ canvas, context: gl, antialias: false });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
// After linking a program three.js asks for its and its shaders' logs: three
// more round trips to the GPU process per program, each waiting behind the
// compositor's frames. A failed program draws nothing, which the browser
// test sees; ?debug turns the checks back on to read why.
renderer.debug.checkShaderErrors = new URLSearchParams(location.search).has('debug');
renderer.setClearColor(0xf4f5f7);
view.appendChild(renderer.domElement);
state.marks.renderer = performance.now();

const scene = new THREE.Scene();
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);  // KnowRob's maps are z-up
const camera = new THREE.PerspectiveCamera(50, 1, 0.02, 200);
camera.up.set(0, 0, 1);
camera.position.set(4, -4, 3);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(1, 1, 0.8);
// Every line (the grid, the boxes' edges, joints, trajectories) has its
// colour per vertex and shares this material; the boxes too have their
// colours per vertex, in materials that differ from it only in opacity (a
// uniform): the first frame is drawn with one shader program, which costs a
// compile of a large part of a second on SwiftShader before its first draw.
// The lines have a MeshBasicMaterial (three.js draws a LineSegments as lines
// whatever its material; a LineBasicMaterial's program key differs in a
// field its shader ignores) and are "transparent" only to share the boxes'
// program (opaque ones get another); opacity 1 and depth writes keep them
// opaque lines, drawn before the boxes (renderOrder 0).
// Nothing is lit (no lights, no normals): boxes and lines have flat colours,
// and the mesh's atlas is made of photographs, lit as they were taken.
const lineMaterial = new THREE.MeshBasicMaterial({ vertexColors: true, transparent: true, opacity: 1, depthWrite: true });
const grid = new THREE.GridHelper(10, 20, 0xc8ccd4, 0xdde0e6);
grid.material.dispose();
grid.material = lineMaterial;
grid.rotation.x = Math.PI / 2;
scene.add(grid);
const mapRoot = new THREE.Group();
scene.add(mapRoot);

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  if (labels) labels.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);

let renderQueued = false, renderWanted = false;
function requestRender() {
  renderWanted = true;
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(() => { renderQueued = false; if (renderWanted) renderNow(); });
}
// Nothing is drawn before the objects are in (start() sets state.ready):
// every frame the page shows costs the GPU process a composite of the whole
// window, and the first frame's program is compiled meanwhile (start()).
function renderNow() {
  if (!state.ready) return;
  renderWanted = false;
  const t0 = performance.now();
  renderer.render(scene, camera);
  state.frames++;
  if (state.frames <= 3) state.marks['render' + state.frames] = [t0, performance.now()];
  if (state.firstFrameMs === null) {
    state.firstFrameMs = performance.now();
    state.firstFramePrograms = renderer.info.programs.length;
    // The legend, the labels and the map file's parsing after the GPU has
    // drawn it: the sidebar's new text is rastered on the CPU (SwiftShader)
    // in the GPU process, the atlas decoded on the same two cores.
    whenDrawn((ms) => {
      state.firstFrameDrawnMs = ms;
      drawLegend();
      labelsAfter();
      if (state.onFirstFrame) state.onFirstFrame();
    });
    precompileMeshProgram();
  }
  if (state.mapFrameMs === null && mapRoot.children.length) state.mapFrameMs = performance.now();
  labelsAfter();
}
controls.addEventListener('change', requestRender);

// Calls back with the time the GPU has finished the commands issued so far
// (a fence, polled without blocking): when the first frame was drawn, not
// only issued.
// A lost context answers null: then at once, as nothing more will be drawn.
function whenDrawn(then) {
  const gl = renderer.getContext();
  const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
  gl.flush();
  const poll = () => {
    const status = sync && gl.getSyncParameter(sync, gl.SYNC_STATUS);
    if (status && status !== gl.SIGNALED) { setTimeout(poll, 2); return; }
    if (sync) gl.deleteSync(sync);
    then(performance.now());
  };
  setTimeout(poll, 0);
}

// ---------------------------------------------------------------- labels

// The objects' names as HTML elements over the canvas (CSS2DRenderer), made
// after the first frame and placed only when the view rests: moving them on
// every frame of an orbit costs the page a style and layout pass per frame.
let labels = null;
const labelScene = new THREE.Scene();
const labelCamera = new THREE.Matrix4();
let labelsDirty = true, labelTimer = null;
function labelsAfter() {
  if (state.firstFrameDrawnMs === undefined) return;
  const moved = !labelCamera.equals(camera.matrixWorld);
  if (!moved && !labelsDirty) return;
  if (moved && labels) labels.domElement.style.visibility = 'hidden';
  clearTimeout(labelTimer);
  labelTimer = setTimeout(drawLabels, moved ? 150 : 0);
}
function drawLabels() {
  if (!labels) {
    labels = new CSS2DRenderer();
    labels.domElement.style.position = 'absolute';
    labels.domElement.style.top = '0';
    labels.domElement.style.pointerEvents = 'none';
    labels.setSize(view.clientWidth, view.clientHeight);
    view.appendChild(labels.domElement);
  }
  for (const e of state.objects.values()) {
    if (!e.data.box) continue;
    if (!e.label) {
      const div = document.createElement('div');
      div.className = 'label';
      div.textContent = e.data.label;
      e.label = new CSS2DObject(div);
      labelScene.add(e.label);
    }
    // CSS2D labels ignore their parents' flags: each is placed in the world.
    e.label.visible = showLabel(e);
    if (e.label.visible) {
      e.label.position.set(0, 0, e.data.box.size[2] / 2 + 0.03).applyMatrix4(e.matrix);
      e.label.element.classList.toggle('hit', state.highlighted.has(e.data.iri));
    }
  }
  labels.render(labelScene, camera);
  labels.domElement.style.visibility = '';
  labelCamera.copy(camera.matrixWorld);
  labelsDirty = false;
}

// --------------------------------------------------------------- helpers

function localName(iri) {
  const i = Math.max(iri.lastIndexOf('#'), iri.lastIndexOf('/'));
  return i >= 0 ? iri.slice(i + 1) : iri;
}
const classColours = new Map();
function classColour(cls) {
  const key = cls || 'none';
  if (!classColours.has(key)) {
    let h = 0;
    for (const c of key) h = (h * 31 + c.charCodeAt(0)) >>> 0;
    classColours.set(key, new THREE.Color().setHSL((h % 360) / 360, 0.55, 0.5));
  }
  return classColours.get(key);
}
function matrixOf(pose) {
  const m = new THREE.Matrix4();
  m.set(...pose);  // Matrix4.set takes row-major order, as the KB states poses
  return m;
}
function quoteAtom(iri) {
  return "'" + iri.replace(/\\/g, '\\\\').replace(/'/g, "\\'") + "'";
}
function valueText(v) {
  if (typeof v === 'string') return v.startsWith('http') ? localName(v) : v;
  if (typeof v === 'number') return String(v);
  if (Array.isArray(v)) return '[' + v.map(valueText).join(', ') + ']';
  if (v && typeof v === 'object') {
    if ('literal' in v) return JSON.stringify(v.literal);
    if ('functor' in v) return v.functor + '(' + v.args.map(valueText).join(', ') + ')';
    if ('var' in v) return v.var;
    if ('term' in v) return v.term;
  }
  return JSON.stringify(v);
}
function iriStrings(v, out) {
  if (typeof v === 'string') out.add(v);
  else if (Array.isArray(v)) v.forEach((x) => iriStrings(x, out));
  else if (v && typeof v === 'object') {
    if (Array.isArray(v.args)) v.args.forEach((x) => iriStrings(x, out));
  }
  return out;
}
async function getJson(url, reply = null) {
  const r = await (reply || fetch(url));
  if (!r.ok) throw new Error(url + ': ' + (await r.text()));
  return r.json();
}
// The reply index.html asked for before the modules loaded (once), else a fresh one.
function prefetched(key, url) {
  const early = window.somkbPrefetch && window.somkbPrefetch[key];
  if (early) delete window.somkbPrefetch[key];
  return getJson(url, early);
}

// Streams an ask's JSON lines (POST /api/ask), calling onLine for each.
async function ask(query, onLine, extra = {}) {
  const body = { query, ...extra };
  if (state.time !== null) body.time = state.time;
  const r = await fetch('/api/ask', {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  });
  const reader = r.body.getReader();
  const dec = new TextDecoder();
  let buf = '';
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buf += dec.decode(value, { stream: true });
    let nl;
    while ((nl = buf.indexOf('\n')) >= 0) {
      const line = buf.slice(0, nl);
      buf = buf.slice(nl + 1);
      if (line.trim()) onLine(JSON.parse(line));
    }
  }
  if (buf.trim()) onLine(JSON.parse(buf));
}

// --------------------------------------------------------------- map file

// Width and height from a PNG's or JPEG's header (null for another format).
function imageSize(b) {
  const be = (i, n) => { let v = 0; for (let k = 0; k < n; k++) v = v * 256 + b[i + k]; return v; };
  if (b.length > 24 && b[0] === 0x89 && b[1] === 0x50 && b[2] === 0x4e && b[3] === 0x47) return [be(16, 4), be(20, 4)];
  if (b.length > 4 && b[0] === 0xff && b[1] === 0xd8) {
    for (let i = 2; i + 9 < b.length && b[i] === 0xff;) {
      const m = b[i + 1];
      if (m >= 0xc0 && m <= 0xcf && m !== 0xc4 && m !== 0xc8 && m !== 0xcc) return [be(i + 7, 2), be(i + 5, 2)];
      i += 2 + be(i + 2, 2);
    }
  }
  return null;
}

// A GLTFLoader plugin: textures decoded at the size the view can show (two
// texels per pixel of the drawing buffer at most), by the browser's image
// decoder off the main thread. The capture's atlas has ten times the pixels
// of the view, and SwiftShader uploads and mipmaps every one on the CPU.
function fittedTextures(parser) {
  const loader = {
    isImageBitmapLoader: true,  // hands loadImageSource an ImageBitmap
    load(url, onLoad, onProgress, onError) {
      fetch(url).then((r) => r.blob()).then(async (blob) => {
        const size = imageSize(new Uint8Array(await blob.slice(0, 65536).arrayBuffer()));
        const options = { premultiplyAlpha: 'none', colorSpaceConversion: 'none' };
        const budget = 2 * renderer.domElement.width * renderer.domElement.height;
        if (size && size[0] * size[1] > budget) {
          const k = Math.sqrt(budget / (size[0] * size[1]));
          options.resizeWidth = Math.max(1, Math.round(size[0] * k));
          options.resizeHeight = Math.max(1, Math.round(size[1] * k));
          options.resizeQuality = 'medium';
        }
        const bitmap = await createImageBitmap(blob, options);
        state.textures.push({ source: size, drawn: [bitmap.width, bitmap.height] });
        return bitmap;
      }).then(onLoad, onError);
    },
  };
  return {
    name: 'somkb_fitted_textures',
    loadTexture(index) {
      const def = parser.json.textures[index];
      // Others (a basisu or webp extension, no createImageBitmap) as GLTFLoader does.
      if (def.source === undefined || typeof createImageBitmap === 'undefined') return null;
      return parser.loadTextureImage(index, def.source, loader);
    },
  };
}

async function parseGltf(data, base) {
  const gltf = await new GLTFLoader().register(fittedTextures).parseAsync(data, base);
  // The atlas is made of photographs, lit as they were taken: unlit drawing
  // shows them as they are and costs a texture lookup per pixel, not PBR
  // (and no normals to upload).
  gltf.scene.traverse((m) => {
    if (!m.isMesh || !m.material || m.material.isMeshBasicMaterial) return;
    const old = m.material;
    const colours = !!m.geometry.attributes.color;
    if (!old.map && !colours) { light(); return; }
    m.material = new THREE.MeshBasicMaterial({ map: old.map, vertexColors: colours, side: old.side });
    m.geometry.deleteAttribute('normal');
    old.dispose();
  });
  return gltf;
}

// The program of a textured glb's surface (parseGltf's material), linked by
// the GPU process after it has drawn the first frame, while the file is
// parsed and its atlas decoded: the mesh's first frame then finds it made
// (three.js shares programs by their parameters) instead of waiting for the
// link (a large part of a second on SwiftShader) before its first draw.
function precompileMeshProgram() {
  const f = state.mapFile;
  if (!f || !(f.name.endsWith('.glb') || f.name.endsWith('.gltf'))) return;
  const standIn = new THREE.Scene();
  standIn.add(new THREE.Mesh(new THREE.BufferGeometry(),
    new THREE.MeshBasicMaterial({ map: new THREE.Texture(), side: THREE.DoubleSide })));
  renderer.compile(standIn, camera);
}

// Lights only for a map file whose material is lit (a PLY mesh, a glb
// without texture or colours): the boxes and lines do without.
let lit = false;
function light() {
  if (lit) return;
  lit = true;
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8890a0, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.2);
  sun.position.set(3, -2, 6);
  scene.add(sun);
}

// Fetched at once (index.html asks for it as soon as the map's summary names
// it), parsed as it comes (the atlas decoded by the browser off the main
// thread), drawn only after `drawn` (the first frame with the objects, drawn
// by the GPU): uploading megabytes would hold that frame back.
async function loadMapFile(files, drawn) {
  const file = files.find((f) => f.kind === 'mesh') || files.find((f) => f.kind === 'cloud');
  if (!file) return;
  state.mapFile = file;
  // The page's lighter .glb (a JPEG atlas at the size the page draws, no
  // normals) when the server has one; the KB's file otherwise.
  const url = file.page_url || file.url;
  const early = window.somkbPrefetch && window.somkbPrefetch.mapFile;
  if (early) delete window.somkbPrefetch.mapFile;
  const prefetchedFile = early ? await early : null;
  const r = await (prefetchedFile && prefetchedFile.url === url ? prefetchedFile.reply : fetch(url));
  if (!r.ok) throw new Error(url + ': ' + (await r.text()));
  const data = await r.arrayBuffer();
  state.marks.mapBytes = performance.now();
  if (file.name.endsWith('.glb') || file.name.endsWith('.gltf')) {
    // A .gltf's other files are relative to its URL.
    const base = file.url.slice(0, file.url.lastIndexOf('/') + 1);
    const gltf = await parseGltf(file.name.endsWith('.glb') ? data : new TextDecoder().decode(data), base);
    state.marks.mapParsed = performance.now();
    await drawn;
    mapRoot.add(gltf.scene);
    return;
  }
  await drawn;
  const geom = new PLYLoader().parse(data);
  if (geom.index) {
    geom.computeVertexNormals();
    light();
    const mat = new THREE.MeshLambertMaterial({
      vertexColors: !!geom.attributes.color, color: geom.attributes.color ? 0xffffff : 0xb0b4bc,
      side: THREE.DoubleSide,
    });
    mapRoot.add(new THREE.Mesh(geom, mat));
  } else {
    const mat = new THREE.PointsMaterial({
      size: 0.012, vertexColors: !!geom.attributes.color, color: geom.attributes.color ? 0xffffff : 0x8088a0,
    });
    mapRoot.add(new THREE.Points(geom, mat));
  }
}

// --------------------------------------------------------------- objects

// All boxes are in three layers (faint walls and floors, the rest, what an
// answer names), each one geometry of the boxes' corners with their colours
// per vertex: three draw calls whatever the number of objects, and the same
// program as the lines (instancing would need another). Their edges, the
// joints and trajectories are segments of one vertex-coloured geometry; all
// are rebuilt when anything changes (a few thousand vertices).
const OPACITY = { slab: 0.06, box: 0.35, hit: 0.75 };
const unitBox = new THREE.BoxGeometry(1, 1, 1);
const UNIT_CORNERS = unitBox.attributes.position.array, UNIT_INDEX = unitBox.index.array;
const BOX_VERTICES = UNIT_CORNERS.length / 3, BOX_TRIANGLES = UNIT_INDEX.length / 3;
const boxLayers = {};
for (const [name, opacity] of Object.entries(OPACITY)) {
  const layer = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshBasicMaterial({
    vertexColors: true, transparent: true, opacity, depthWrite: false,
  }));
  layer.visible = false;
  layer.renderOrder = name === 'slab' ? 1 : name === 'box' ? 2 : 3;
  layer.userData.iris = [];  // the IRI of each box in the layer, in order
  boxLayers[name] = layer;
  scene.add(layer);
}
const overlay = new THREE.LineSegments(new THREE.BufferGeometry(), lineMaterial);
overlay.frustumCulled = false;
scene.add(overlay);

function buildObject(o) {
  const entry = { data: o, matrix: new THREE.Matrix4(), visible: false, colour: classColour(o.class), label: null, slab: false };
  if (o.box) {
    const [x, y, z] = o.box.size;
    // Walls and floors: thin and large; drawn faintly so that what is in the
    // room stays visible through them.
    entry.slab = Math.max(x, y, z) > 1.5 && Math.min(x, y, z) < 0.15;
  }
  state.objects.set(o.iri, entry);
  return entry;
}

// Labels for the objects that are not another's part (a handle, a hinge)
// nor walls, unless an answer or a click names them: fewer overlapping names.
const partOf = new Set();
function showLabel(entry) {
  const iri = entry.data.iri;
  return entry.visible && (state.highlighted.has(iri) || state.selected === iri ||
    (!entry.slab && !partOf.has(iri)));
}
function placeObject(entry, o) {
  entry.data = o;
  entry.visible = !!(o.pose && o.box);
  if (o.pose) entry.matrix.copy(matrixOf(o.pose));
}

// Fills the box layers and the overlay's segments from the objects' state.
const scratch = new THREE.Matrix4(), corner = new THREE.Vector3(), tint = new THREE.Color();
const EDGE_HIT = new THREE.Color(0x806000);
function drawScene() {
  const members = { slab: [], box: [], hit: [] };
  for (const [iri, e] of state.objects) {
    if (!e.visible) continue;
    members[state.highlighted.has(iri) ? 'hit' : e.slab ? 'slab' : 'box'].push(e);
  }
  for (const [name, list] of Object.entries(members)) {
    const layer = boxLayers[name];
    const pos = new Float32Array(list.length * BOX_VERTICES * 3), col = new Float32Array(pos.length);
    const index = new Uint32Array(list.length * UNIT_INDEX.length);
    list.forEach((e, i) => {
      const [x, y, z] = e.data.box.size;
      scratch.copy(e.matrix).multiply(new THREE.Matrix4().makeScale(x, y, z));
      const c = name === 'hit' ? HIGHLIGHT : e.colour;
      for (let v = 0; v < BOX_VERTICES; v++) {
        const k = (i * BOX_VERTICES + v) * 3;
        corner.fromArray(UNIT_CORNERS, v * 3).applyMatrix4(scratch).toArray(pos, k);
        c.toArray(col, k);
      }
      for (let t = 0; t < UNIT_INDEX.length; t++) index[i * UNIT_INDEX.length + t] = UNIT_INDEX[t] + i * BOX_VERTICES;
    });
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    g.setIndex(new THREE.BufferAttribute(index, 1));
    layer.geometry.dispose();
    layer.geometry = g;
    layer.visible = list.length > 0;
    layer.userData.iris = list.map((e) => e.data.iri);
  }

  const pos = [], col = [];
  const segment = (a, b, c) => { pos.push(a.x, a.y, a.z, b.x, b.y, b.z); col.push(c.r, c.g, c.b, c.r, c.g, c.b); };
  // The boxes' 12 edges: corners i and j differ in one coordinate's sign.
  for (const name of ['slab', 'box', 'hit']) for (const e of members[name]) {
    const [x, y, z] = e.data.box.size;
    const c = name === 'hit' ? EDGE_HIT : tint.copy(e.colour).multiplyScalar(0.7);
    const at = (i) => corner.set((i & 1 ? 0.5 : -0.5) * x, (i & 2 ? 0.5 : -0.5) * y, (i & 4 ? 0.5 : -0.5) * z)
      .applyMatrix4(e.matrix).clone();
    const p = [0, 1, 2, 3, 4, 5, 6, 7].map(at);
    for (let i = 0; i < 8; i++) for (const bit of [1, 2, 4]) if (!(i & bit)) segment(p[i], p[i | bit], c);
  }
  drawJointsAndTrajectories(segment);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  overlay.geometry.dispose();
  overlay.geometry = g;
  labelsDirty = true;
  requestRender();
}

// Joints as arrows along their axis (and the arc a hinge opens through,
// dashed); opening trajectories as polylines.
const TRAJECTORY = new THREE.Color(0xd03070), HINGED = new THREE.Color(0x2060e0), PRISMATIC = new THREE.Color(0x20a040);
function drawJointsAndTrajectories(segment) {
  for (const { data: o } of state.objects.values()) {
    if (o.trajectory && o.trajectory.length > 1) {
      const pts = o.trajectory.map(([x, y, z]) => new THREE.Vector3(x, y, z));
      for (let i = 1; i < pts.length; i++) segment(pts[i - 1], pts[i], TRAJECTORY);
    }
    const j = o.joint;
    if (!j || !j.axis) continue;
    const axis = new THREE.Vector3(...j.axis).normalize();
    let origin = j.origin ? new THREE.Vector3(...j.origin) : null;
    if (!origin && o.pose) origin = new THREE.Vector3(o.pose[3], o.pose[7], o.pose[11]);
    if (!origin) continue;
    const colour = j.type === 'hinged' ? HINGED : PRISMATIC;
    const len = j.type === 'prismatic' ? Math.max(j.max || 0.3, 0.15) : 0.6;
    // The arrow: its shaft and a head of four barbs.
    const tip = origin.clone().addScaledVector(axis, len);
    segment(origin, tip, colour);
    const side = new THREE.Vector3(1, 0, 0);
    if (Math.abs(side.dot(axis)) > 0.9) side.set(0, 1, 0);
    side.sub(axis.clone().multiplyScalar(side.dot(axis))).normalize();
    const other = axis.clone().cross(side);
    const back = tip.clone().addScaledVector(axis, -0.06);
    for (const d of [side, side.clone().negate(), other, other.clone().negate()]) {
      segment(tip, back.clone().addScaledVector(d, 0.035), colour);
    }
    if (j.type === 'hinged' && o.pose) {
      // The arc the object's centre sweeps about the axis from min to max.
      const centre = new THREE.Vector3(o.pose[3], o.pose[7], o.pose[11]);
      const r0 = centre.clone().sub(origin);
      r0.sub(axis.clone().multiplyScalar(r0.dot(axis)));
      const radius = j.radius || r0.length();
      if (radius > 1e-3) {
        r0.setLength(radius);
        const lo = j.min || 0, hi = j.max === null || j.max === undefined ? Math.PI / 2 : j.max;
        const at = (i) => r0.clone().applyAxisAngle(axis, lo + (hi - lo) * i / 32).add(origin);
        for (let i = 0; i < 32; i += 2) segment(at(i), at(i + 1), colour);
      }
    }
  }
}

async function loadObjects(list = null) {
  const url = state.time === null ? '/api/objects' : '/api/objects?time=' + state.time;
  if (!list) list = await getJson(url);
  partOf.clear();
  for (const o of list) for (const p of o.parts) partOf.add(p);
  const seen = new Set();
  for (const o of list) {
    seen.add(o.iri);
    const entry = state.objects.get(o.iri) || buildObject(o);
    placeObject(entry, o);
  }
  for (const [iri, entry] of state.objects) if (!seen.has(iri)) entry.visible = false;
  drawScene();
  if (state.firstFrameDrawnMs !== undefined) drawLegend();
}

function drawLegend() {
  const classes = new Map();
  for (const { data: o } of state.objects.values()) if (o.box) classes.set(o.class || 'none', classColour(o.class));
  const ul = $('legend');
  ul.textContent = '';
  for (const [cls, c] of [...classes].sort()) {
    const li = document.createElement('li');
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = '#' + c.getHexString();
    li.append(sw, cls === 'none' ? '(no class)' : localName(cls));
    ul.append(li);
  }
}

// The horizontal direction from the map's centre `c` towards where the
// viewer should stand: the open side of the room, that the fronts face.
// From the capture's camera views when the KB has them (they saw the fronts);
// else from each front's centre to its handle (a handle stands out of its
// front into the room); else a fixed corner.
function viewSide(c, views) {
  const flat = (v) => new THREE.Vector3(v.x, v.y, 0);
  if (views && views.length) {
    const pos = new THREE.Vector3(), fwd = new THREE.Vector3();
    for (const v of views) { pos.add(new THREE.Vector3(...v.position)); fwd.add(new THREE.Vector3(...v.forward)); }
    pos.divideScalar(views.length);
    const away = flat(pos.sub(c));
    if (away.length() > 0.3) return away.normalize();
    const back = flat(fwd.negate());
    if (back.length() > 1e-3) return back.normalize();
  }
  const out = new THREE.Vector3();
  for (const e of state.objects.values()) {
    if (!e.visible) continue;
    const at = new THREE.Vector3().setFromMatrixPosition(e.matrix);
    for (const p of e.data.parts) {
      const h = state.objects.get(p);
      if (!h || !h.visible || !/handle/i.test(h.data.class || '')) continue;
      const d = flat(new THREE.Vector3().setFromMatrixPosition(h.matrix).sub(at));
      if (d.length() > 1e-3) out.add(d.normalize());
    }
  }
  if (out.length() > 1e-3) return out.normalize();
  return new THREE.Vector3(0.8, -1.1, 0).normalize();
}

function frameScene(views) {
  // The furniture and what is in it, not the room's walls (nor a cloud of
  // the whole room), so that the objects fill the view.
  const box = new THREE.Box3();
  for (const e of state.objects.values()) {
    if (!e.visible || e.slab) continue;
    const [x, y, z] = e.data.box.size;
    box.union(new THREE.Box3(new THREE.Vector3(-x / 2, -y / 2, -z / 2), new THREE.Vector3(x / 2, y / 2, z / 2)).applyMatrix4(e.matrix));
  }
  if (box.isEmpty()) box.expandByObject(mapRoot);
  if (box.isEmpty()) return;
  const c = box.getCenter(new THREE.Vector3());
  const radius = box.getSize(new THREE.Vector3()).length() / 2;
  // Far enough for the bounding sphere to fit the narrower field of view,
  // from 30 degrees above the horizon.
  const vfov = THREE.MathUtils.degToRad(camera.fov);
  const hfov = 2 * Math.atan(Math.tan(vfov / 2) * camera.aspect);
  const dist = radius / Math.sin(Math.min(vfov, hfov) / 2);
  const side = viewSide(c, views);
  const elev = THREE.MathUtils.degToRad(30);
  state.viewSide = side.toArray();
  controls.target.copy(c);
  camera.position.copy(c).addScaledVector(side, dist * Math.cos(elev)).add(new THREE.Vector3(0, 0, dist * Math.sin(elev)));
  camera.near = radius / 250;
  camera.far = radius * 40;
  camera.updateProjectionMatrix();
  controls.update();
}

// --------------------------------------------------------------- highlight

function applyHighlight() {
  drawScene();
}

// --------------------------------------------------------------- console

function showAnswers(rows, vars) {
  const div = $('answers');
  div.textContent = '';
  if (!rows.length) return;
  const table = document.createElement('table');
  const head = table.insertRow();
  for (const v of vars) { const th = document.createElement('th'); th.textContent = v; head.append(th); }
  for (const row of rows.slice(0, 200)) {
    const tr = table.insertRow();
    for (const v of vars) tr.insertCell().textContent = valueText(row[v]);
  }
  div.append(table);
}

async function runQuery() {
  const q = $('query').value.trim();
  if (!q) return;
  const status = $('ask-status');
  status.className = '';
  status.textContent = 'asking…';
  state.lastAnswer = undefined;
  const rows = [];
  let vars = [];
  const t0 = performance.now();
  let error = null;
  try {
    await ask(q, (line) => {
      if (line.solution) {
        if (!vars.length) vars = Object.keys(line.solution);
        rows.push(line.solution);
      } else if (line.error) {
        error = line.error;
      }
    });
  } catch (e) {
    error = { code: 'network', message: String(e) };
  }
  const hits = new Set();
  for (const row of rows) for (const v of vars) for (const s of iriStrings(row[v], new Set())) {
    if (state.objects.has(s) && state.objects.get(s).data.box) hits.add(s);
  }
  state.highlighted = hits;
  applyHighlight();
  const ul = $('answer-objects');
  ul.textContent = '';
  for (const iri of hits) {
    const li = document.createElement('li');
    li.textContent = state.objects.get(iri).data.label + ' (' + localName(iri) + ')';
    li.dataset.iri = iri;
    li.onclick = () => showObject(iri);
    ul.append(li);
  }
  showAnswers(rows, vars);
  const ms = (performance.now() - t0).toFixed(0);
  if (error) {
    status.className = 'error';
    status.textContent = error.code + ': ' + error.message;
  } else {
    status.textContent = rows.length === 0 ? 'false (' + ms + ' ms)'
      : rows.length + ' solution' + (rows.length > 1 ? 's' : '') + ' (' + ms + ' ms)';
  }
  state.lastAnswer = { rows: rows.length, highlighted: [...hits], error };
}

async function showObject(iri) {
  const entry = state.objects.get(iri);
  $('info-title').textContent = entry ? entry.data.label : localName(iri);
  const q = 'rdf_has(' + quoteAtom(iri) + ', P, O)';
  $('query').value = q;
  const table = document.createElement('table');
  await ask(q, (line) => {
    if (!line.solution) return;
    const tr = table.insertRow();
    tr.insertCell().textContent = valueText(line.solution.P);
    const cell = tr.insertCell();
    const o = line.solution.O;
    cell.textContent = valueText(o);
    if (typeof o === 'string' && state.objects.has(o)) {
      cell.className = 'iri';
      cell.onclick = () => showObject(o);
    }
  }, { limit: 500 });
  const info = $('info');
  info.textContent = '';
  const iriLine = document.createElement('div');
  iriLine.textContent = iri;
  info.append(iriLine, table);
  state.selected = iri;
  applyHighlight();
}

const raycaster = new THREE.Raycaster();
let downAt = null;
renderer.domElement.addEventListener('pointerdown', (e) => { downAt = [e.clientX, e.clientY]; });
renderer.domElement.addEventListener('pointerup', (e) => {
  if (!downAt || Math.hypot(e.clientX - downAt[0], e.clientY - downAt[1]) > 4) return;
  const r = renderer.domElement.getBoundingClientRect();
  const p = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(p, camera);
  const hits = raycaster.intersectObjects(Object.values(boxLayers).filter((l) => l.visible), false)
    .map((h) => h.object.userData.iris[Math.floor(h.faceIndex / BOX_TRIANGLES)]);
  // The smallest box under the cursor: a handle rather than the cupboard around it.
  hits.sort((a, b) => volume(a) - volume(b));
  if (hits.length) showObject(hits[0]);
});
function volume(iri) {
  const [x, y, z] = state.objects.get(iri).data.box.size;
  return x * y * z;
}

// --------------------------------------------------------------- time

function timeLabel(t) {
  return t === null ? 'now' : new Date(t * 1000).toISOString().replace('.000Z', 'Z') + '  (' + t + ')';
}
async function setTimeIndex(i) {
  const slider = $('time');
  slider.value = String(i);
  state.time = i >= state.times.length ? null : state.times[i];
  $('time-label').textContent = timeLabel(state.time);
  await loadObjects();
}
$('time').addEventListener('input', (e) => {
  state.pendingTime = setTimeIndex(Number(e.target.value));
});

// --------------------------------------------------------------- start

$('query').value = PAPER_QUERY;
$('run').addEventListener('click', () => { state.pendingAsk = runQuery(); });
$('query').addEventListener('keydown', (e) => {
  if (e.key === 'Enter' && (e.ctrlKey || e.metaKey)) { e.preventDefault(); state.pendingAsk = runQuery(); }
});

async function start() {
  resize();
  // The one program of the first frame (the grid's, the boxes'), compiled
  // and linked by the GPU process while the objects' reply is parsed.
  renderer.compile(scene, camera);
  state.marks.start = performance.now();
  const [summary, list] = await Promise.all([
    prefetched('map', '/api/map').then((x) => { state.marks.summary = performance.now(); return x; }),
    prefetched('objects', '/api/objects').then((x) => { state.marks.objectsReply = performance.now(); return x; }),
  ]);
  if (summary.maps.length) $('title').textContent = summary.maps.map((m) => (m.label === m.iri ? localName(m.iri) : m.label)).join(', ');
  state.times = summary.times;
  const slider = $('time');
  slider.max = String(state.times.length);  // the last position is "now"
  slider.value = slider.max;
  await loadObjects(list);
  state.marks.objects = performance.now();
  // The boxes are drawn first; the mesh (megabytes to fetch, parse and
  // upload) joins them when it is in, so the first view never waits for it.
  let frameDrawn;
  const drawn = new Promise((resolve) => { frameDrawn = resolve; });
  state.onFirstFrame = frameDrawn;
  const mapLoaded = loadMapFile(summary.files, drawn).then(() => {
    state.marks.mapFile = performance.now();
    requestRender();
  });
  const shown = () => [...state.objects.values()].filter((e) => e.visible).length;
  if (!shown()) { frameDrawn(); await mapLoaded; }  // nothing else to frame
  frameScene(summary.views);
  state.ready = true;
  const status = () => shown() + ' objects' + (state.mapFile ? ', ' + state.mapFile.kind + ' ' + state.mapFile.name : '');
  $('status').textContent = status() + (state.mapFile && state.marks.mapFile === undefined ? ' (loading)' : '');
  // Now, not at the next animation frame: the frame goes out with the
  // status line's, and a loaded machine may be long in starting another.
  renderNow();
  await mapLoaded;
  state.mapReady = true;
  $('status').textContent = status();
}
start().catch((e) => {
  state.errors.push(String(e));
  $('status').textContent = 'cannot load the map: ' + e;
});

// --------------------------------------------------------------- test hooks

window.somkb = {
  state,
  // The boxes drawn: the instances of the box layers.
  boxCount: () => Object.values(boxLayers).reduce((n, l) => n + (l.visible ? l.userData.iris.length : 0), 0),
  // The cache keys of the shader programs three.js has made (the first frame needs one).
  programs: () => renderer.info.programs.map((p) => p.cacheKey),
  boxPosition: (iri) => {
    const e = state.objects.get(iri);
    if (!e || !e.visible) return null;
    return new THREE.Vector3().setFromMatrixPosition(e.matrix).toArray();
  },
  highlighted: () => [...state.highlighted],
  // The page coordinates of an object's centre (null when hidden or off screen).
  screenPoint: (iri) => {
    const e = state.objects.get(iri);
    if (!e || !e.visible) return null;
    const p = new THREE.Vector3().setFromMatrixPosition(e.matrix).project(camera);
    if (Math.abs(p.x) > 1 || Math.abs(p.y) > 1 || p.z > 1) return null;
    const r = renderer.domElement.getBoundingClientRect();
    return [r.left + (p.x + 1) / 2 * r.width, r.top + (1 - p.y) / 2 * r.height];
  },
  // Renders and reads the pixels back in the same task (the drawing buffer
  // is intact until the frame is composited): how many differ from the background.
  nonBackgroundPixels: () => {
    renderNow();
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let n = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - 0xf4) + Math.abs(px[i + 1] - 0xf5) + Math.abs(px[i + 2] - 0xf7) > 24) n++;
    }
    return { nonBackground: n, total: w * h };
  },
  triangles: () => renderer.info.render.triangles,
  canvasSize: () => [renderer.domElement.width, renderer.domElement.height],
  camera: () => ({ position: camera.position.toArray(), target: controls.target.toArray() }),
  // Orbits the camera by `frames` steps, one rendered frame per animation
  // frame; returns each frame's render time and the frame-to-frame intervals (ms).
  orbit: (frames) => new Promise((resolve) => {
    const render = [], interval = [];
    const off = new THREE.Vector3(), up = new THREE.Vector3(0, 0, 1);
    let last = null, i = 0;
    const step = () => {
      const now = performance.now();
      if (last !== null) interval.push(now - last);
      last = now;
      if (i++ >= frames) { resolve({ render, interval }); return; }
      off.copy(camera.position).sub(controls.target).applyAxisAngle(up, 2 * Math.PI / frames);
      camera.position.copy(controls.target).add(off);
      camera.lookAt(controls.target);
      const t0 = performance.now();
      renderNow();
      renderer.getContext().finish();
      render.push(performance.now() - t0);
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }),
  // The sizes of a glb's textures as the page would draw them (base64 bytes).
  gltfTextureSizes: async (base64) => {
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    const gltf = await parseGltf(bytes.buffer, '');
    const sizes = [];
    gltf.scene.traverse((m) => { if (m.material && m.material.map) sizes.push([m.material.map.image.width, m.material.map.image.height]); });
    return { sizes, canvas: [renderer.domElement.width, renderer.domElement.height] };
  },
  setTimeIndex,
  runQuery,
  showObject,
};
