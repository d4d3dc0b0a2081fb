// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of the map page in headless Debian chromium (SwiftShader WebGL, as
// on this GPU-less machine): page load to first frame, frame time while
// orbiting a 60k-triangle mesh (median, p99), and asks over HTTP against the
// socket's in the same run (p50/p99 of the paper's query), on the demo
// kitchen (data/kitchen.ttl) with a generated mesh as its map's CAD model.
// node tools/web/figures.mjs SOMKB_EXE OUT_DIR [--loads N] [--frames N] [--asks N]
import fs from 'node:fs';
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
  console.error('usage: node tools/web/figures.mjs SOMKB_EXE OUT_DIR [--loads N] [--frames N] [--asks N]');
  process.exit(2);
}
const loads = opt('--loads', 5), frames = opt('--frames', 300), asks = opt('--asks', 200);
const { chromium, chromiumPath, reason } = browserOrReason();
if (reason) {
  console.log('skipped: ' + reason);
  process.exit(SKIP);
}

fs.mkdirSync(out, { recursive: true });
const mesh = path.join(out, 'mesh_60k.ply');
writePly(mesh, { triangles: 60000 });
const db = makeKitchenKb(somkb, path.join(out, 'kb'), { mesh });
const socket = path.join(out, 'figures.sock');
const { url, child } = await serve(somkb, db, ['--socket', socket]);
const ms = (x) => x.toFixed(1);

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

const browser = await launch(chromium, chromiumPath);
console.log(`load average at start: ${fs.readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ')} (2 cores)`);
try {
  // Page load to first frame: fresh page each time (nothing cached).
  const firstFrame = [], wall = [];
  let triangles = 0;
  for (let i = 0; i < loads; i++) {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const { page, wallMs } = await openPage(ctx, url);
    firstFrame.push(await page.evaluate(() => window.somkb.state.firstFrameMs));
    console.log('load ' + i + ': ' + JSON.stringify(await page.evaluate(() => ({ ...window.somkb.state.marks, firstFrame: window.somkb.state.firstFrameMs }))));
    wall.push(wallMs);
    triangles = await page.evaluate(() => window.somkb.triangles());
    if (i < loads - 1) await ctx.close();
    else {
      console.log(`page: ${triangles} triangles drawn (60k-triangle mesh + ${await page.evaluate(() => window.somkb.boxCount())} boxes), 1280x800, headless chromium ${browser.version()} (SwiftShader)`);
      console.log(`page load to first frame: median ${ms(percentile(firstFrame, 50))} ms over ${loads} loads (max ${ms(Math.max(...firstFrame))}); goto-to-ready wall median ${ms(percentile(wall, 50))} ms`);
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
  for (let i = 0; i < 20; i++) { await httpAsk(); await sock.ask(PAPER_QUERY); }
  const th = [], ts = [];
  for (let i = 0; i < asks; i++) {
    let t0 = performance.now();
    await httpAsk();
    th.push(performance.now() - t0);
    t0 = performance.now();
    const line = await sock.ask(PAPER_QUERY);
    ts.push(performance.now() - t0);
    if (!line.done) throw new Error('socket ask failed: ' + JSON.stringify(line));
  }
  sock.close();
  const r = (a, b) => (a / b).toFixed(2);
  console.log(`ask (paper query) over HTTP: p50 ${ms(percentile(th, 50))} ms, p99 ${ms(percentile(th, 99))} ms; ` +
    `socket: p50 ${ms(percentile(ts, 50))} ms, p99 ${ms(percentile(ts, 99))} ms; ` +
    `HTTP/socket p50 ${r(percentile(th, 50), percentile(ts, 50))}x, p99 ${r(percentile(th, 99), percentile(ts, 99))}x (${asks} each, interleaved)`);
} finally {
  await browser.close();
  await stop(child);
}
