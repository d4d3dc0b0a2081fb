// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of the map page in headless Debian chromium (SwiftShader WebGL, as
// on this GPU-less machine): page load to first frame, frame time while
// orbiting a 60k-triangle mesh (median, p99), and asks over HTTP against the
// socket's in the same run (p50/p99 of the paper's query), on the demo
// kitchen (data/kitchen.ttl) with a generated mesh as its map's CAD model, or
// on a KB given by --kb (e.g. tools/demo's built.db with its textured mesh.glb).
// Each load prints where its time went (ms since navigation start).
// Loads alternate with a bare WebGL page's (the peer: a fresh context made
// and cleared once), each timed to the frame issued and to the frame drawn
// (a WebGL fence signalled: the GPU process has done it).
// --unthrottled: chromium without its frame rate limit (see harness.mjs).
// --peer-page DIR: another build of the page (DIR/index.html, DIR/app.js
// the bundle, DIR/style.css if it has one, e.g. from an older commit) loaded
// in turn with this one from the same server, its files answered by the
// browser's routing: the two pages' first frames in the same run.
// node tools/web/figures.mjs SOMKB_EXE OUT_DIR [--kb DB] [--loads N] [--frames N] [--asks N] [--unthrottled] [--peer-page DIR]
import fs from 'node:fs';
import http from 'node:http';
import net from 'node:net';
import path from 'node:path';
import {
  browserOrReason, launch, makeKitchenKb, openPage, PAPER_QUERY, percentile, serve, SKIP, stop, writePly,
} from './harness.mjs';

const args = process.argv.slice(2);
const [somkb, out] = args;
const opt = (name, def) => {
  const i = args.indexOf(name);
  return i >= 0 ? Number(args[i + 1]) : def;
};
if (!somkb || !out) {
  console.error('usage: node tools/web/figures.mjs SOMKB_EXE OUT_DIR [--kb DB] [--loads N] [--frames N] [--asks N] [--unthrottled] [--peer-page DIR]');
  process.exit(2);
}
const loads = opt('--loads', 5), frames = opt('--frames', 300), asks = opt('--asks', 200);
const { chromium, chromiumPath, reason } = browserOrReason();
if (reason) {
  console.log('skipped: ' + reason);
  process.exit(SKIP);
}

fs.mkdirSync(out, { recursive: true });
const kbIndex = args.indexOf('--kb');
let db;
if (kbIndex >= 0) {
  db = path.resolve(args[kbIndex + 1]);
} else {
  const mesh = path.join(out, 'mesh_60k.ply');
  writePly(mesh, { triangles: 60000 });
  db = makeKitchenKb(somkb, path.join(out, 'kb'), { mesh });
}
const socket = path.join(out, 'figures.sock');
const { url, child } = await serve(somkb, db, ['--socket', socket]);
const ms = (x) => x.toFixed(1);

// CPU seconds used so far by this script's descendants: chromium's processes
// (with the children they reaped) and the server apart. On a loaded machine
// the wall times above mostly wait for a core; this is the work a load is.
function cpuSeconds() {
  const procs = new Map();
  for (const d of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const stat = fs.readFileSync(`/proc/${d}/stat`, 'utf8');
      const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      // fields from the state on: ppid is 2nd; utime, stime, cutime, cstime 12th-15th
      procs.set(Number(d), { ppid: Number(f[1]), ticks: Number(f[11]) + Number(f[12]) + Number(f[13]) + Number(f[14]) });
    } catch { /* gone meanwhile */ }
  }
  const mine = new Set([process.pid]);
  let grew = true;
  while (grew) {
    grew = false;
    for (const [pid, p] of procs) if (!mine.has(pid) && mine.has(p.ppid)) { mine.add(pid); grew = true; }
  }
  let browserTicks = 0, serverTicks = 0;
  for (const pid of mine) {
    if (pid === process.pid) continue;
    if (pid === child.pid) serverTicks += procs.get(pid).ticks;
    else browserTicks += procs.get(pid).ticks;
  }
  return { browser: browserTicks / 100, server: serverTicks / 100 };
}

// One ask on the Unix socket: the time to its done line.
function socketAsker() {
  const conn = net.createConnection(socket);
  let buf = '', waiting = null, id = 0;
  conn.on('data', (d) => {
    buf += d;
    let nl;
    while ((nl = buf.indexOf('\n')) >= 0) {
      const line = JSON.parse(buf.slice(0, nl));
      buf = buf.slice(nl + 1);
      if ((line.done || line.error) && waiting) { const w = waiting; waiting = null; w(line); }
    }
  });
  const ready = new Promise((r) => conn.once('connect', r));
  return {
    ready,
    ask: (query) => new Promise((resolve) => {
      waiting = resolve;
      conn.write(JSON.stringify({ id: ++id, op: 'ask', query }) + '\n');
    }),
    close: () => conn.end(),
  };
}

const unthrottled = args.includes('--unthrottled');
const browser = await launch(chromium, chromiumPath, { unthrottled });
const BARE_PAGE = '<!doctype html><canvas id="c" width="880" height="800"></canvas><script>' +
  'const gl = document.getElementById("c").getContext("webgl2"); gl.clearColor(1, 0, 0, 1);' +
  'gl.clear(gl.COLOR_BUFFER_BIT); const s = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0); gl.flush();' +
  'const poll = () => gl.getSyncParameter(s, gl.SYNC_STATUS) === gl.SIGNALED ? (window.drawn = performance.now()) : setTimeout(poll, 2);' +
  'setTimeout(poll, 0); requestAnimationFrame(() => { window.done = performance.now(); });</script>';
const loadavg = () => fs.readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
console.log(`load average at start: ${loadavg()} (2 cores); chromium ${unthrottled ? 'without its frame rate limit' : 'at 60 Hz'}`);
try {
  // Page load to first frame: fresh page each time (nothing cached).
  const firstFrame = [], firstDrawn = [], mapFrame = [], wall = [], cpuBrowser = [], cpuServer = [];
  // The floor under any page's figure in the same run: a fresh context that
  // makes a WebGL context and clears it once (SwiftShader starting up), its
  // frame issued and drawn timed as the page's are.
  const bareWall = [], bareCpu = [], bareIssued = [], bareDrawn = [];
  const bare = async () => {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const cpu0 = cpuSeconds(), t0 = Date.now();
    const page = await ctx.newPage();
    // Navigated to as the map page is (its times since navigation start),
    // from the same origin; playwright answers it.
    const bareUrl = new URL('/bare-webgl.html', url).href;
    await page.route(bareUrl, (route) => route.fulfill({ contentType: 'text/html', body: BARE_PAGE }));
    await page.goto(bareUrl);
    await page.waitForFunction(() => window.done !== undefined && window.drawn !== undefined, null, { timeout: 120000 });
    bareWall.push(Date.now() - t0);
    bareCpu.push((cpuSeconds().browser - cpu0.browser) * 1000);
    const [issued, drawn] = await page.evaluate(() => [window.done, window.drawn]);
    bareIssued.push(issued);
    bareDrawn.push(drawn);
    await ctx.close();
  };
  const peerIndex = args.indexOf('--peer-page');
  const peerDir = peerIndex >= 0 ? path.resolve(args[peerIndex + 1]) : null;
  const peerIssued = [], peerDrawn = [], peerMap = [];
  const files = { '/': ['index.html', 'text/html'], '/assets/app.js': ['app.js', 'application/javascript'],
                  '/assets/style.css': ['style.css', 'text/css'] };
  const pageFile = (u) => u.origin === new URL(url).origin && files[u.pathname] !== undefined;
  const peer = async () => {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    await ctx.route(pageFile, (route) => {
      const [name, type] = files[new URL(route.request().url()).pathname];
      const file = path.join(peerDir, name);
      if (!fs.existsSync(file)) return route.fulfill({ status: 404, body: '' });
      return route.fulfill({ contentType: type, body: fs.readFileSync(file) });
    });
    const { page } = await openPage(ctx, url);
    const [issued, drawn, mapMs] = await page.evaluate(async () => {
      const s = window.somkb.state;
      for (let k = 0; k < 500 && s.firstFrameDrawnMs === undefined && 'firstFrameDrawnMs' in s; k++) await new Promise((r) => setTimeout(r, 20));
      return [s.firstFrameMs, s.firstFrameDrawnMs ?? null, s.mapFrameMs];
    });
    peerIssued.push(issued);
    peerMap.push(mapMs ?? NaN);
    if (drawn !== null) peerDrawn.push(drawn);
    await ctx.close();
    return [issued, drawn];
  };
  let triangles = 0;
  for (let i = 0; i < loads; i++) {
    await bare();
    const peerTimes = peerDir ? await peer() : null;
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    // Beside a peer, the page's own files pass through the same routing (its cost on both).
    if (peerDir) await ctx.route(pageFile, (route) => route.continue());
    const cpu0 = cpuSeconds();
    const { page, wallMs } = await openPage(ctx, url);
    await page.waitForFunction(() => window.somkb.state.firstFrameDrawnMs !== undefined, null, { timeout: 120000 });
    const cpu1 = cpuSeconds();
    cpuBrowser.push((cpu1.browser - cpu0.browser) * 1000);
    cpuServer.push((cpu1.server - cpu0.server) * 1000);
    const t = await page.evaluate(() => {
      const s = window.somkb.state, r = (x) => (x === undefined || x === null ? x : Math.round(x));
      const nav = performance.getEntriesByType('navigation')[0];
      const res = {};
      for (const e of performance.getEntriesByType('resource')) {
        res[e.name.replace(/^https?:\/\/[^/]+/, '').replace(/\?.*$/, '')] = [r(e.startTime), r(e.responseEnd)];
      }
      const marks = {};
      for (const [k, v] of Object.entries(s.marks)) marks[k] = Array.isArray(v) ? v.map(r) : r(v);
      return { html: r(nav.responseEnd), domContentLoaded: r(nav.domContentLoadedEventEnd), ...marks,
        firstFrame: r(s.firstFrameMs), firstFrameDrawn: r(s.firstFrameDrawnMs), programs: s.firstFramePrograms,
        mapFrame: r(s.mapFrameMs), fetched: res, firstFrameMs: s.firstFrameMs, drawnMs: s.firstFrameDrawnMs, mapFrameMs: s.mapFrameMs };
    });
    firstFrame.push(t.firstFrameMs);
    firstDrawn.push(t.drawnMs);
    mapFrame.push(t.mapFrameMs ?? NaN);
    delete t.firstFrameMs;
    delete t.drawnMs;
    delete t.mapFrameMs;
    console.log('load ' + i + ': ' + JSON.stringify(t) + ` | bare page: issued ${Math.round(bareIssued[i])}, drawn ${Math.round(bareDrawn[i])}` +
      (peerTimes ? ` | peer page: issued ${Math.round(peerTimes[0])}` + (peerTimes[1] === null ? '' : `, drawn ${Math.round(peerTimes[1])}`) : ''));
    wall.push(wallMs);
    triangles = await page.evaluate(() => window.somkb.triangles());
    if (i < loads - 1) await ctx.close();
    else {
      const file = await page.evaluate(() => window.somkb.state.mapFile && window.somkb.state.mapFile.name);
      console.log(`page: ${triangles} triangles drawn (map ${file} + ${await page.evaluate(() => window.somkb.boxCount())} boxes), 1280x800, headless chromium ${browser.version()} (SwiftShader)`);
      const ratio = (a, b) => (percentile(a, 50) / percentile(b, 50)).toFixed(2);
      console.log(`page load to first frame (objects): issued median ${ms(percentile(firstFrame, 50))} ms (max ${ms(Math.max(...firstFrame))}), ` +
        `drawn median ${ms(percentile(firstDrawn, 50))} ms (max ${ms(Math.max(...firstDrawn))}) over ${loads} loads; ` +
        `bare WebGL page (same run, alternating): issued median ${ms(percentile(bareIssued, 50))} ms, drawn median ${ms(percentile(bareDrawn, 50))} ms; ` +
        `page/bare ${ratio(firstFrame, bareIssued)}x issued, ${ratio(firstDrawn, bareDrawn)}x drawn`);
      if (peerDir) {
        console.log(`peer page ${peerDir} (same run, alternating): issued median ${ms(percentile(peerIssued, 50))} ms (max ${ms(Math.max(...peerIssued))})` +
          (peerDrawn.length ? `, drawn median ${ms(percentile(peerDrawn, 50))} ms` : '') +
          `; page/peer ${ratio(firstFrame, peerIssued)}x issued` + (peerDrawn.length ? `, ${ratio(firstDrawn, peerDrawn)}x drawn` : '') +
          `; its frame with the map file median ${ms(percentile(peerMap, 50))} ms (page/peer ${ratio(mapFrame, peerMap)}x)`);
      }
      console.log(`to the first frame with the map file: median ${ms(percentile(mapFrame, 50))} ms (max ${ms(Math.max(...mapFrame))}); goto-to-both wall median ${ms(percentile(wall, 50))} ms; ` +
        `bare page goto-to-drawn wall median ${ms(percentile(bareWall, 50))} ms`);
      console.log(`CPU per load (goto to the frame with the map file): chromium median ${ms(percentile(cpuBrowser, 50))} ms, server median ${ms(percentile(cpuServer, 50))} ms; ` +
        `bare page chromium CPU median ${ms(percentile(bareCpu, 50))} ms; load average now ${loadavg()}`);
      // Orbit the mesh: one rendered frame per animation frame.
      await page.evaluate(() => window.somkb.orbit(5));  // warm-up (shader compile)
      const o = await page.evaluate((n) => window.somkb.orbit(n), frames);
      console.log(`orbit render time per frame: median ${ms(percentile(o.render, 50))} ms, p99 ${ms(percentile(o.render, 99))} ms, max ${ms(Math.max(...o.render))} ms over ${frames} frames`);
      console.log(`orbit frame interval: median ${ms(percentile(o.interval, 50))} ms, p99 ${ms(percentile(o.interval, 99))} ms, frames over 50 ms: ${o.interval.filter((x) => x > 50).length}`);
      // A picture of what was measured; a loaded machine may not give one in time.
      await page.screenshot({ path: path.join(out, 'figures_mesh.png'), timeout: 60000 })
        .catch((e) => console.log('no screenshot: ' + e.message.split('\n')[0]));
      await ctx.close();
    }
  }

  // Asks: the paper's query, interleaved HTTP and socket, after a warm-up.
  const sock = socketAsker();
  await sock.ready;
  const httpAsk = async () => {
    const r = await fetch(new URL('/api/ask', url), {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ query: PAPER_QUERY }),
    });
    const text = await r.text();
    if (!text.includes('"done":true')) throw new Error('HTTP ask failed: ' + text);
  };
  // The same over node's http module on one kept-alive connection: what the
  // server costs, without fetch's own (undici's) per-request overhead.
  const agent = new http.Agent({ keepAlive: true, maxSockets: 1 });
  const body = JSON.stringify({ query: PAPER_QUERY });
  const u = new URL('/api/ask', url);
  const agentAsk = () => new Promise((resolve, reject) => {
    const req = http.request({ host: u.hostname, port: u.port, path: u.pathname, method: 'POST', agent,
      headers: { 'Content-Type': 'application/json', 'Content-Length': Buffer.byteLength(body) } }, (res) => {
      let text = '';
      res.on('data', (d) => { text += d; });
      res.on('end', () => (text.includes('"done":true') ? resolve() : reject(new Error('HTTP ask failed: ' + text))));
    });
    req.on('error', reject);
    req.end(body);
  });
  for (let i = 0; i < 20; i++) { await httpAsk(); await agentAsk(); await sock.ask(PAPER_QUERY); }
  const th = [], ta = [], ts = [];
  for (let i = 0; i < asks; i++) {
    let t0 = performance.now();
    await httpAsk();
    th.push(performance.now() - t0);
    t0 = performance.now();
    await agentAsk();
    ta.push(performance.now() - t0);
    t0 = performance.now();
    const line = await sock.ask(PAPER_QUERY);
    ts.push(performance.now() - t0);
    if (!line.done) throw new Error('socket ask failed: ' + JSON.stringify(line));
  }
  sock.close();
  agent.destroy();
  const r = (a, b) => (a / b).toFixed(2);
  console.log(`ask (paper query) over HTTP with fetch: p50 ${ms(percentile(th, 50))} ms, p99 ${ms(percentile(th, 99))} ms; ` +
    `with node:http keep-alive: p50 ${ms(percentile(ta, 50))} ms, p99 ${ms(percentile(ta, 99))} ms; ` +
    `socket: p50 ${ms(percentile(ts, 50))} ms, p99 ${ms(percentile(ts, 99))} ms; ` +
    `fetch/socket p50 ${r(percentile(th, 50), percentile(ts, 50))}x, p99 ${r(percentile(th, 99), percentile(ts, 99))}x; ` +
    `node:http/socket p50 ${r(percentile(ta, 50), percentile(ts, 50))}x, p99 ${r(percentile(ta, 99), percentile(ts, 99))}x (${asks} each, interleaved)`);
} finally {
  await browser.close();
  await stop(child);
}
