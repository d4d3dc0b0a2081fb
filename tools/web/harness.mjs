// SPDX-License-Identifier: BSD-3-Clause
//
// Shared by the map page's browser test (tests/server/web) and its figures
// driver (tools/web/figures.mjs): a test KB made from data/kitchen.ttl, a
// `somkb serve --http` on it, and headless Debian chromium driven by
// playwright-core (Playwright's own browser downloads are not used).
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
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

export async function launch(chromium, chromiumPath) {
  // SwiftShader: WebGL on the CPU, as on a machine without a GPU.
  return chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox',
           '--disable-dev-shm-usage', '--disable-gpu-vsync', '--disable-frame-rate-limit'],
  });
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
