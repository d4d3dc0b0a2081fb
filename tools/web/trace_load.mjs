// SPDX-License-Identifier: BSD-3-Clause
//
// Where a load of the map page spends its time: one load in headless Debian
// chromium (SwiftShader, as figures.mjs) under a chromium trace, written to
// OUT_DIR/trace.json (opens in chrome://tracing or Perfetto), and a summary
// of the renderer's and the GPU process's main threads from navigation to the
// frame with the map file: their busiest kinds of work and longest tasks.
// node tools/web/trace_load.mjs SOMKB_EXE OUT_DIR [--kb DB] [--warm N]
// (--warm N: N untraced loads first, so the server's caches are as in a
// figures run's later loads.)
import fs from 'node:fs';
import path from 'node:path';
import { browserOrReason, launch, makeKitchenKb, openPage, serve, SKIP, stop } from './harness.mjs';

const args = process.argv.slice(2);
const [somkb, out] = args;
if (!somkb || !out) {
  console.error('usage: node tools/web/trace_load.mjs SOMKB_EXE OUT_DIR [--kb DB] [--warm N]');
  process.exit(2);
}
const { chromium, chromiumPath, reason } = browserOrReason();
if (reason) {
  console.log('skipped: ' + reason);
  process.exit(SKIP);
}
fs.mkdirSync(out, { recursive: true });
const kbAt = args.indexOf('--kb');
const db = kbAt >= 0 ? path.resolve(args[kbAt + 1]) : makeKitchenKb(somkb, path.join(out, 'kb'));
const warmAt = args.indexOf('--warm');
const warm = warmAt >= 0 ? Number(args[warmAt + 1]) : 1;
const { url, child } = await serve(somkb, db);
const browser = await launch(chromium, chromiumPath);
const traceFile = path.join(out, 'trace.json');
try {
  for (let i = 0; i < warm; i++) {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    await openPage(ctx, url);
    await ctx.close();
  }
  const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await ctx.newPage();
  await browser.startTracing(page, {
    path: traceFile,
    categories: ['devtools.timeline', 'disabled-by-default-devtools.timeline', 'blink.user_timing', 'v8',
      'gpu', 'toplevel', 'loading', 'netlog'],
  });
  await page.goto(url, { timeout: 120000 });
  await page.waitForFunction(() => window.somkb && window.somkb.state.mapReady &&
    (!window.somkb.state.mapFile || window.somkb.state.mapFrameMs !== null), null, { timeout: 120000 });
  await page.waitForFunction(() => window.somkb.state.firstFrameDrawnMs !== undefined, null, { timeout: 120000 });
  const marks = await page.evaluate(() => {
    const s = window.somkb.state, r = (x) => (typeof x === 'number' ? Math.round(x) : x);
    const m = {};
    for (const [k, v] of Object.entries(s.marks)) m[k] = Array.isArray(v) ? v.map(r) : r(v);
    return { ...m, firstFrame: r(s.firstFrameMs), firstFrameDrawn: r(s.firstFrameDrawnMs), mapFrame: r(s.mapFrameMs) };
  });
  await browser.stopTracing();
  await ctx.close();
  console.log('page marks (ms since navigation): ' + JSON.stringify(marks));

  const events = JSON.parse(fs.readFileSync(traceFile, 'utf8')).traceEvents;
  const threads = new Map();
  for (const e of events) if (e.ph === 'M' && e.name === 'thread_name') threads.set(`${e.pid}:${e.tid}`, e.args.name);
  const nav = events.find((e) => e.name === 'navigationStart' && e.args && e.args.data && /^http/.test(e.args.data.documentLoaderURL || ''));
  const t0 = nav ? nav.ts : Math.min(...events.filter((e) => e.ts).map((e) => e.ts));
  const end = t0 + (marks.mapFrame ?? marks.firstFrameDrawn) * 1000 + 200000;
  const byThread = new Map();
  for (const e of events) {
    if (e.ph !== 'X' || !e.dur || e.ts < t0 || e.ts > end) continue;
    const name = threads.get(`${e.pid}:${e.tid}`) || '';
    if (!/CrRendererMain|CrGpuMain|VizCompositorThread/.test(name)) continue;
    const key = `${name} (pid ${e.pid})`;
    if (!byThread.has(key)) byThread.set(key, []);
    byThread.get(key).push(e);
  }
  for (const [thread, list] of byThread) {
    list.sort((a, b) => a.ts - b.ts || b.dur - a.dur);
    // Top-level slices only (not inside another on the same thread), then
    // the names one level down inside each, summed.
    const top = [];
    let until = -1;
    for (const e of list) if (e.ts >= until) { top.push(e); until = e.ts + e.dur; }
    const busy = top.reduce((n, e) => n + e.dur, 0) / 1000;
    const inner = new Map();
    let j = 0;
    for (const t of top) {
      for (; j < list.length && list[j].ts < t.ts + t.dur; j++) {
        const e = list[j];
        if (e === t || e.ts < t.ts) continue;
        const k = e.name;
        inner.set(k, (inner.get(k) || 0) + e.dur / 1000);
      }
    }
    console.log(`\n${thread}: busy ${busy.toFixed(0)} ms of the ${((end - t0) / 1000).toFixed(0)} ms traced`);
    console.log('  longest tasks (start ms since navigation, ms):');
    for (const e of [...top].sort((a, b) => b.dur - a.dur).slice(0, 8)) {
      const detail = e.args && e.args.src_func ? ' ' + e.args.src_func : '';
      console.log(`    ${((e.ts - t0) / 1000).toFixed(0).padStart(6)}  ${(e.dur / 1000).toFixed(1).padStart(7)}  ${e.name}${detail}`);
    }
    console.log('  inside them, by name (ms, nested counted in each level):');
    for (const [k, v] of [...inner].sort((a, b) => b[1] - a[1]).slice(0, 12)) console.log(`    ${v.toFixed(1).padStart(8)}  ${k}`);
  }
  console.log('\ntrace: ' + traceFile);
} finally {
  await browser.close();
  await stop(child);
}
