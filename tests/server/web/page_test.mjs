// SPDX-License-Identifier: BSD-3-Clause
//
// The map page in a real browser (Debian's chromium through playwright-core):
// `somkb serve --http` on the demo kitchen (data/kitchen.ttl) with a cloud
// the map links to; the canvas renders, every perceived object with a box is
// in the scene, the paper's query highlights its container, the time slider
// moves Cup67 as its perceptions say, clicking an object lists its triples.
// Exits 77 (skipped) when chromium or playwright-core is missing.
// node page_test.mjs SOMKB_EXE OUT_DIR   (the screenshot goes to OUT_DIR)
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import {
  browserOrReason, glb, launch, makeKitchenKb, openPage, PAPER_QUERY, root, serve, SKIP, stop, writePly,
} from '../../../tools/web/harness.mjs';

const [somkb, out] = process.argv.slice(2);
if (!somkb || !out) {
  console.error('usage: node page_test.mjs SOMKB_EXE OUT_DIR');
  process.exit(2);
}
const { chromium, chromiumPath, reason } = browserOrReason();
if (reason) {
  console.log('skipped: ' + reason);
  process.exit(SKIP);
}

const KR = 'http://knowrob.org/kb/knowrob.owl#';
const checks = [];
function check(name, fn) { checks.push([name, fn]); }

fs.mkdirSync(out, { recursive: true });
const cloud = path.join(out, 'floor_cloud.ply');
writePly(cloud, { points: 4000 });
const db = makeKitchenKb(somkb, path.join(out, 'kb'), { cloud });
const { url, child } = await serve(somkb, db);
const browser = await launch(chromium, chromiumPath);
let failed = 0;
try {
  const { page, errors } = await openPage(browser, url);
  const api = async (p) => (await fetch(new URL(p, url))).json();
  const objects = await api('/api/objects');

  check('the page loads without script errors', async () => {
    assert.deepEqual(errors, []);
    assert.deepEqual(await page.evaluate(() => window.somkb.state.errors), []);
  });

  check('the canvas renders the map (non-background pixels)', async () => {
    const px = await page.evaluate(() => window.somkb.nonBackgroundPixels());
    assert.ok(px.nonBackground > px.total * 0.02, `only ${px.nonBackground} of ${px.total} pixels drawn`);
    const kind = await page.evaluate(() => window.somkb.state.mapFile && window.somkb.state.mapFile.kind);
    assert.equal(kind, 'cloud');
  });

  check('the first view faces the fronts: their handles are nearer the camera than they are', async () => {
    const at = (o) => [o.pose[3], o.pose[7], o.pose[11]];
    const byIri = new Map(objects.map((o) => [o.iri, o]));
    const pairs = [];
    for (const o of objects) for (const p of o.parts) {
      const h = byIri.get(p);
      if (o.pose && h && h.pose && /Handle/.test(h.class || '')) pairs.push([at(o), at(h)]);
    }
    assert.ok(pairs.length >= 5, `${pairs.length} fronts with handles`);
    const { position } = await page.evaluate(() => window.somkb.camera());
    const d = (a) => Math.hypot(a[0] - position[0], a[1] - position[1], a[2] - position[2]);
    const facing = pairs.filter(([front, handle]) => d(handle) < d(front)).length;
    assert.equal(facing, pairs.length, `${facing} of ${pairs.length} handles face the camera`);
  });

  check('one box per object with a box and a pose now', async () => {
    const expected = objects.filter((o) => o.box && o.pose).length;
    assert.ok(expected >= 20, `the kitchen has ${expected} boxes`);
    assert.equal(await page.evaluate(() => window.somkb.boxCount()), expected);
  });

  check("the paper's query highlights the cup's container", async () => {
    await page.fill('#query', PAPER_QUERY);
    await page.click('#run');
    await page.waitForFunction(() => window.somkb.state.lastAnswer !== undefined);
    const answer = await page.evaluate(() => window.somkb.state.lastAnswer);
    assert.equal(answer.error, null);
    assert.equal(answer.rows, 1);
    assert.deepEqual(answer.highlighted, [KR + 'Cupboard1']);
    const listed = await page.locator('#answer-objects li').allTextContents();
    assert.equal(listed.length, 1);
    assert.match(listed[0], /Cupboard1/);
    assert.match(await page.locator('#ask-status').textContent(), /1 solution/);
  });

  check('the time slider replays the perceptions: Cup67 moves', async () => {
    const times = await page.evaluate(() => window.somkb.state.times);
    const cup = KR + 'Cup67';
    const zNow = (await page.evaluate((iri) => window.somkb.boxPosition(iri), cup))[2];
    assert.ok(Math.abs(zNow - 0.1) < 1e-6, `Cup67 is at z ${zNow} now`);
    const i = times.indexOf(1700000000);
    assert.ok(i >= 0, 'the perception times include 1700000000');
    await page.locator('#time').evaluate((el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, i);
    await page.evaluate(() => window.somkb.state.pendingTime);
    const zThen = (await page.evaluate((iri) => window.somkb.boxPosition(iri), cup))[2];
    assert.ok(Math.abs(zThen - 0.95) < 1e-6, `Cup67 is at z ${zThen} at 1700000000`);
    assert.match(await page.locator('#time-label').textContent(), /2023-11-14/);
    await page.screenshot({ path: path.join(out, 'map_page_t0.png') });
    // Back to now.
    await page.locator('#time').evaluate((el) => {
      el.value = el.max;
      el.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await page.evaluate(() => window.somkb.state.pendingTime);
    const zBack = (await page.evaluate((iri) => window.somkb.boxPosition(iri), cup))[2];
    assert.ok(Math.abs(zBack - 0.1) < 1e-6);
  });

  check('clicking an object shows its triples and fills a query', async () => {
    // Project Cup67's centre to the page and click there: the smallest box under the cursor wins.
    const xy = await page.evaluate((iri) => window.somkb.screenPoint(iri), KR + 'Cup67');
    assert.ok(xy, 'Cup67 is in view');
    await page.mouse.click(xy[0], xy[1]);
    await page.waitForFunction(() => window.somkb.state.selected !== undefined);
    const selected = await page.evaluate(() => window.somkb.state.selected);
    assert.equal(selected, KR + 'Cup67');
    assert.equal(await page.inputValue('#query'), `rdf_has('${KR}Cup67', P, O)`);
    const rows = await page.locator('#info table tr').count();
    assert.ok(rows >= 5, `${rows} triples shown`);
    assert.match(await page.locator('#info').textContent(), /cup 67/);
  });

  check("a glb's atlas is decoded at most two texels per drawn pixel, its aspect kept; a small one as it is", async () => {
    const big = await page.evaluate((b) => window.somkb.gltfTextureSizes(b), glb(2600, 2000).toString('base64'));
    assert.equal(big.sizes.length, 1);
    const [w, h] = big.sizes[0];
    const budget = 2 * big.canvas[0] * big.canvas[1];
    assert.ok(w * h <= budget * 1.01 && w * h > budget * 0.95, `${w}x${h} for a ${big.canvas.join('x')} canvas`);
    assert.ok(Math.abs(w / h - 1.3) < 0.01, `${w}x${h} keeps 2600x2000's aspect`);
    const small = await page.evaluate((b) => window.somkb.gltfTextureSizes(b), glb(64, 32).toString('base64'));
    assert.deepEqual(small.sizes, [[64, 32]]);
  });

  check('the first frame has the boxes, one shader program, and does not wait for the map file', async () => {
    // A second page whose map file the browser holds back until the first
    // frame is out; then it joins the boxes.
    const held = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    let release, asked = false;
    const released = new Promise((r) => { release = r; });
    await held.route('**/map/files/**', async (route) => {
      asked = true;
      await released;
      await route.continue();
    });
    try {
      await held.goto(url);
      await held.waitForFunction(() => window.somkb && window.somkb.state.firstFrameMs !== null, null, { timeout: 120000 });
      const first = await held.evaluate(() => {
        const s = window.somkb.state;
        return { mapFrame: s.mapFrameMs, programs: s.firstFramePrograms, boxes: window.somkb.boxCount(),
                 size: window.somkbPrefetch.size, canvas: window.somkb.canvasSize() };
      });
      assert.ok(asked, 'the page asked for its map file before its first frame');
      assert.equal(first.mapFrame, null, 'no frame with the map file yet');
      assert.equal(first.boxes, objects.filter((o) => o.box && o.pose).length);
      assert.equal(first.programs, 1, `the first frame needed ${first.programs} programs: ` +
        JSON.stringify(await held.evaluate(() => window.somkb.programs())));
      assert.deepEqual(first.canvas, first.size, 'the canvas keeps the size index.html made its context at');
      const px = await held.evaluate(() => window.somkb.nonBackgroundPixels());
      assert.ok(px.nonBackground > px.total * 0.02, `only ${px.nonBackground} of ${px.total} pixels drawn`);
      // The legend comes once the first frame is drawn: a swatch per class of the boxes.
      await held.waitForFunction(() => window.somkb.state.firstFrameDrawnMs !== undefined, null, { timeout: 120000 });
      const classes = new Set(objects.filter((o) => o.box).map((o) => o.class || 'none'));
      assert.equal(await held.locator('#legend li').count(), classes.size);
      release();
      await held.waitForFunction(() => window.somkb.state.mapReady && window.somkb.state.mapFrameMs !== null, null, { timeout: 120000 });
      const after = await held.evaluate(() => ({ first: window.somkb.state.firstFrameMs, map: window.somkb.state.mapFrameMs,
                                                 programs: window.somkb.programs().length }));
      assert.ok(after.map > after.first, `the map file's frame (${after.map} ms) comes after the first (${after.first} ms)`);
      assert.equal(after.programs, 2, 'the cloud adds its points program');
    } finally {
      release();
      await held.close();
    }
  });

  check("a glb mesh comes to the page lighter: a JPEG atlas it draws as it is, valid glTF", async () => {
    // A second server whose map's mesh is a glb with a 2600x2000 PNG atlas.
    const mesh = path.join(out, 'atlas_mesh.glb');
    fs.writeFileSync(mesh, glb(2600, 2000));
    const meshDb = makeKitchenKb(somkb, path.join(out, 'kb_mesh'), { mesh });
    const second = await serve(somkb, meshDb);
    try {
      const summary = await (await fetch(new URL('/api/map', second.url))).json();
      assert.equal(summary.files[0].page_url, '/map/files/0/page.glb');
      const reply = await fetch(new URL(summary.files[0].page_url, second.url));
      assert.equal(reply.status, 200);
      assert.match(reply.headers.get('x-somkb-page-glb'), /^lighter: 1 PNG as JPEG/);
      const bytes = new Uint8Array(await reply.arrayBuffer());
      assert.equal(Number(reply.headers.get('content-length')), bytes.length);
      assert.ok(bytes.length < fs.statSync(mesh).size, `${bytes.length} bytes, the file ${fs.statSync(mesh).size}`);
      const validator = path.join(root, 'tools/node/node_modules/gltf-validator');
      if (fs.existsSync(validator)) {
        const report = await createRequire(import.meta.url)(validator).validateBytes(bytes);
        assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages.slice(0, 5)));
      } else {
        console.log('     (gltf-validator is not installed in tools/node: the page .glb was not validated)');
      }
      const { page: meshPage, errors: meshErrors } = await openPage(browser, second.url);
      try {
        assert.deepEqual(meshErrors, []);
        const s = await meshPage.evaluate(() => ({
          textures: window.somkb.state.textures, mapFrame: window.somkb.state.mapFrameMs,
          fetched: performance.getEntriesByType('resource').map((e) => new URL(e.name).pathname),
        }));
        assert.ok(s.fetched.includes('/map/files/0/page.glb'), JSON.stringify(s.fetched));
        assert.ok(!s.fetched.includes('/map/files/0'), 'the KB\'s file itself was not fetched');
        assert.ok(s.mapFrame !== null, 'a frame with the mesh');
        assert.equal(s.textures.length, 1);
        const [w, h] = s.textures[0].source;
        assert.ok(w * h <= 1 << 20 && Math.abs(w / h - 1.3) < 0.01, `the served atlas is ${w}x${h}`);
        assert.deepEqual(s.textures[0].drawn, s.textures[0].source, 'drawn at the size it came');
        const px = await meshPage.evaluate(() => window.somkb.nonBackgroundPixels());
        assert.ok(px.nonBackground > px.total * 0.02, `only ${px.nonBackground} of ${px.total} pixels drawn`);
      } finally {
        await meshPage.close();
      }
    } finally {
      await stop(second.child);
    }
  });

  for (const [name, fn] of checks) {
    try {
      await fn();
      console.log('ok   ' + name);
    } catch (e) {
      failed++;
      console.log('FAIL ' + name + '\n     ' + (e && e.message));
    }
  }
  // The artefact: the page after the paper's query, at "now".
  await page.fill('#query', PAPER_QUERY);
  await page.click('#run');
  await page.waitForFunction(() => (window.somkb.state.lastAnswer?.highlighted?.length ?? 0) > 0);
  await page.screenshot({ path: path.join(out, 'map_page.png') });
  console.log('screenshot: ' + path.join(out, 'map_page.png'));
} finally {
  await browser.close();
  await stop(child);
}
console.log(`${checks.length - failed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
