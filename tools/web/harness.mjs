// SPDX-License-Identifier: BSD-3-Clause
//
// Shared by the map page's browser test (tests/server/web) and its figures
// driver (tools/web/figures.mjs): a test KB made from data/kitchen.ttl, a
// `somkb serve --http` on it, and headless Debian chromium driven by
// playwright-core (Playwright's own browser downloads are not used).
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import zlib from 'node:zlib';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const SKIP = 77;  // ctest SKIP_RETURN_CODE

export const PAPER_QUERY =
  "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), " +
  "rdf_has(B, knowrob:openingTrajectory, Traj), " +
  "findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), Points).";

// playwright-core from tools/web/node_modules and the chromium binary, or
// the reason they are missing (the caller skips).
export function browserOrReason() {
  const chromiumPath = process.env.SOMKB_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(chromiumPath))
    return { reason: `${chromiumPath} is missing: run tools/bootstrap (apt package chromium)` };
  let chromium;
  try {
    chromium = createRequire(path.join(root, 'tools/web/package.json'))('playwright-core').chromium;
  } catch (e) {
    return { reason: 'playwright-core is missing from tools/web/node_modules: run tools/bootstrap' };
  }
  return { chromium, chromiumPath };
}

// SwiftShader: WebGL on the CPU, as on a machine without a GPU. Frames at
// the display's rate (60 Hz), as a browser on a desktop draws them.
// `unthrottled` (figures.mjs --unthrottled) drops that limit, as this harness
// did at first: headless chromium's display compositor then draws the whole
// window as fast as it can (a chromium trace: one SwiftShader composite and
// read-back of 1280x800 after another, 0.1-1.4 s each on a loaded machine),
// and every WebGL round trip of the page waits behind them in the GPU
// process: the page's first frame came 4x later, a bare WebGL page's not at
// all (it waits for nothing from the GPU).
export async function launch(chromium, chromiumPath, { unthrottled = false } = {}) {
  const args = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox', '--disable-dev-shm-usage'];
  if (unthrottled) args.push('--disable-gpu-vsync', '--disable-frame-rate-limit');
  return chromium.launch({ executablePath: chromiumPath, headless: true, args });
}

export function run(cmd, args) {
  const r = spawnSync(cmd, args, { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} failed (${r.status}): ${r.stderr}`);
  return r.stdout;
}

// An ASCII PLY: a floor of points (cloud) or a grid of `triangles` triangles
// under the kitchen (mesh), coloured so that the page's vertex colours show.
export function writePly(file, { triangles = 0, points = 0 }) {
  const lines = [];
  if (triangles > 0) {
    const n = Math.ceil(Math.sqrt(triangles / 2));
    const verts = [], faces = [];
    for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) {
      const x = -0.5 + 4 * i / n, y = -0.5 + 4 * j / n;
      const z = 0.02 * Math.sin(i * 0.7) * Math.cos(j * 0.5);
      verts.push(`${x.toFixed(4)} ${y.toFixed(4)} ${z.toFixed(4)} ${120 + (i % 100)} ${140} ${160 + (j % 90)}`);
    }
    for (let j = 0; j < n && faces.length < triangles; j++) for (let i = 0; i < n && faces.length < triangles; i++) {
      const a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      faces.push(`3 ${a} ${b} ${d}`);
      if (faces.length < triangles) faces.push(`3 ${a} ${d} ${c}`);
    }
    lines.push('ply', 'format ascii 1.0', `element vertex ${verts.length}`,
      'property float x', 'property float y', 'property float z',
      'property uchar red', 'property uchar green', 'property uchar blue',
      `element face ${faces.length}`, 'property list uchar int vertex_indices', 'end_header', ...verts, ...faces);
  } else {
    const n = Math.ceil(Math.sqrt(points));
    const verts = [];
    for (let j = 0; j < n; j++) for (let i = 0; i < n; i++)
      verts.push(`${(-0.5 + 4 * i / n).toFixed(4)} ${(-0.5 + 4 * j / n).toFixed(4)} 0 ${90 + (i * 7) % 120} 110 ${140 + (j * 5) % 100}`);
    lines.push('ply', 'format ascii 1.0', `element vertex ${verts.length}`,
      'property float x', 'property float y', 'property float z',
      'property uchar red', 'property uchar green', 'property uchar blue', 'end_header', ...verts);
  }
  fs.writeFileSync(file, lines.join('\n') + '\n');
}

// A KB file from data/kitchen.ttl; `cloud`/`mesh`: a PLY the map links to.
export function makeKitchenKb(somkb, dir, { cloud = null, mesh = null } = {}) {
  fs.mkdirSync(dir, { recursive: true });
  const db = path.join(dir, 'kitchen.db');
  for (const f of [db, db + '-wal', db + '-shm']) fs.rmSync(f, { force: true });
  run(somkb, ['--quiet', '--kb', db, 'load', path.join(root, 'data/kitchen.ttl')]);
  const link = (prop, file) => run(somkb, ['--kb', db, 'query',
    `rdf_assert(knowrob:'DemoKitchenMap', knowrob:'${prop}', literal('${file}'))`]);
  if (cloud) link('linkToMapFile', cloud);
  if (mesh) link('pathToCadModel', mesh);
  return db;
}

// Starts `somkb --kb DB serve --http 127.0.0.1:0 [extra...]`; resolves with
// the URL it prints and the child process.
export function serve(somkb, db, extra = []) {
  return new Promise((resolve, reject) => {
    const child = spawn(somkb, ['--quiet', '--kb', db, 'serve', '--http', '127.0.0.1:0', ...extra],
      { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error('somkb serve printed no URL in 20 s: ' + err)), 20000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/map page: (http\S+)/);
      if (m) { clearTimeout(timer); resolve({ url: m[1], child }); }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`somkb serve exited ${code}: ${err}`)); });
  });
}

export function stop(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null) return resolve();
    child.removeAllListeners('exit');
    child.on('exit', () => resolve());
    child.kill('SIGTERM');
  });
}

// Loads the page and waits for its first frame with the objects and then for
// one with the map file in it too (the page draws the boxes first).
export async function openPage(browser, url, viewport = { width: 1280, height: 800 }) {
  const page = await browser.newPage({ viewport });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  const t0 = Date.now();
  await page.goto(url, { timeout: 120000 });
  await page.waitForFunction(() => window.somkb && window.somkb.state.firstFrameMs !== null &&
    window.somkb.state.mapReady && (!window.somkb.state.mapFile || window.somkb.state.mapFrameMs !== null),
  null, { timeout: 120000 });
  return { page, errors, wallMs: Date.now() - t0 };
}

export function percentile(values, p) {
  const s = [...values].sort((a, b) => a - b);
  if (!s.length) return NaN;
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil(p / 100 * s.length) - 1))];
}

// A PNG (8-bit RGB) of width x height, its colour a gradient: for the page's
// texture tests without an image library.
export function png(width, height) {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (buf) => {
    let c = 0xffffffff;
    for (const b of buf) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (type, data) => {
    const head = Buffer.alloc(8);
    head.writeUInt32BE(data.length, 0);
    head.write(type, 4, 'latin1');
    const tail = Buffer.alloc(4);
    tail.writeUInt32BE(crc(Buffer.concat([head.subarray(4), data])), 0);
    return Buffer.concat([head, data, tail]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8;  // bits per channel
  ihdr[9] = 2;  // RGB
  const row = 1 + 3 * width;
  const raw = Buffer.alloc(row * height);
  for (let y = 0; y < height; y++) for (let x = 0; x < width; x++) {
    const i = y * row + 1 + 3 * x;
    raw[i] = (x * 255 / width) | 0;
    raw[i + 1] = (y * 255 / height) | 0;
    raw[i + 2] = 128;
  }
  return Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk('IHDR', ihdr),
    chunk('IDAT', zlib.deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]);
}

// A binary glTF 2.0: one textured quad whose atlas is a width x height PNG.
export function glb(width, height) {
  const pos = new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]);
  const uv = new Float32Array([0, 1, 1, 1, 1, 0, 0, 0]);
  const idx = new Uint16Array([0, 1, 2, 0, 2, 3]);
  const image = png(width, height);
  const parts = [Buffer.from(pos.buffer), Buffer.from(uv.buffer), Buffer.from(idx.buffer), image];
  const views = [];
  let offset = 0;
  for (const p of parts) {
    views.push({ buffer: 0, byteOffset: offset, byteLength: p.length });
    offset += Math.ceil(p.length / 4) * 4;
  }
  const bin = Buffer.alloc(offset);
  parts.forEach((p, i) => p.copy(bin, views[i].byteOffset));
  const json = {
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0, TEXCOORD_0: 1 }, indices: 2, material: 0 }] }],
    materials: [{ pbrMetallicRoughness: { baseColorTexture: { index: 0 } } }],
    textures: [{ source: 0 }], images: [{ bufferView: 3, mimeType: 'image/png' }],
    buffers: [{ byteLength: bin.length }], bufferViews: views,
    accessors: [
      { bufferView: 0, componentType: 5126, count: 4, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] },
      { bufferView: 1, componentType: 5126, count: 4, type: 'VEC2' },
      { bufferView: 2, componentType: 5123, count: 6, type: 'SCALAR' },
    ],
  };
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const header = Buffer.alloc(12), jsonHead = Buffer.alloc(8), binHead = Buffer.alloc(8);
  header.write('glTF', 0, 'latin1');
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + text.length + 8 + bin.length, 8);
  jsonHead.writeUInt32LE(text.length, 0);
  jsonHead.write('JSON', 4, 'latin1');
  binHead.writeUInt32LE(bin.length, 0);
  binHead.write('BIN\0', 4, 'latin1');
  return Buffer.concat([header, jsonHead, text, binHead, bin]);
}
