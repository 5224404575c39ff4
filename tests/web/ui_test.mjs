// Browser test of `icutter serve`: Debian's Chromium, driven by playwright-core with real
// mouse and key events, on the demo shape and on a real mesh of ICUTTER_DATA.
//   node tests/web/ui_test.mjs ICUTTER WEB_FIXTURE OUT_DIR
// For each mesh: a Shift-stroke along a junction whose part is known (web_fixture gives
// its 3D points; they are projected with the page's camera, window.icutter.getCamera()),
// the part that comes back against the known part (IoU), accept, undo, redo, a second
// part, rename and hide, an error shown for a stroke off the mesh, exports parsed and
// counted, the session found again after a reload and after a server restart. On the demo
// also: flip, isoline keys and slider, a refining stroke, Esc, a saved session reopened,
// delete and its undo, meshes opened with the file dialog and by drag and drop, a broken
// upload refused. Screenshots go to OUT_DIR.
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(new URL('../../web/package.json', import.meta.url));
const { chromium } = require('playwright-core');

const [icutter, fixtureBin, outDir] = process.argv.slice(2);
if (!icutter || !fixtureBin || !outDir) {
  console.error('usage: node ui_test.mjs ICUTTER WEB_FIXTURE OUT_DIR');
  process.exit(2);
}
fs.mkdirSync(outDir, { recursive: true });
const source = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const dataDir = process.env.ICUTTER_DATA || path.join(source, '../shared/data');
const MIN_IOU = 0.9;
let failures = 0;

function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
  return ok;
}

function iou(a, b) {
  const A = new Set(a), B = new Set(b);
  let inter = 0;
  for (const x of A) if (B.has(x)) inter += 1;
  return inter / (A.size + B.size - inter || 1);
}

// Starts `icutter serve`; resolves with {url, proc} once it prints the address.
function serve(args) {
  return new Promise((resolve, reject) => {
    const proc = spawn(icutter, ['serve', ...args, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`icutter serve did not start: ${out}`)), 60000);
    const onData = (d) => {
      out += d;
      const m = out.match(/open (http:\/\/[^ ]+\/)/);
      if (m) { clearTimeout(timer); resolve({ url: m[1], proc, out }); }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`icutter serve exited (${code}): ${out}`)); });
  });
}

function stop(server) {
  return new Promise((resolve) => {
    server.proc.removeAllListeners('exit');
    server.proc.on('exit', resolve);
    server.proc.kill('SIGTERM');
  });
}

// World points to the page's CSS pixels with the page's own camera (FORMATS.md).
function project(camera, p) {
  const mul = (m, v) => [0, 1, 2, 3].map((i) => m[i] * v[0] + m[4 + i] * v[1] + m[8 + i] * v[2] + m[12 + i] * v[3]);
  const clip = mul(camera.projection, mul(camera.view, [p[0], p[1], p[2], 1]));
  if (clip[3] <= 0) return null;
  return [(clip[0] / clip[3] + 1) / 2 * camera.width, (1 - clip[1] / clip[3]) / 2 * camera.height];
}

async function state(page) {
  await page.evaluate(() => window.icutter.idle());
  return page.evaluate(() => window.icutter.getState());
}

async function drawStroke(page, pixels) {
  const box = await page.locator('#view').boundingBox();
  await page.keyboard.down('Shift');
  await page.mouse.move(box.x + pixels[0][0], box.y + pixels[0][1]);
  await page.mouse.down();
  for (const [x, y] of pixels.slice(1)) await page.mouse.move(box.x + x, box.y + y);
  await page.mouse.up();
  await page.keyboard.up('Shift');
  await page.waitForTimeout(50);
}

// Draws the case's stroke in the page's view of the case's camera; returns the IoU.
async function strokeCase(page, c, label) {
  await page.evaluate((cam) => window.icutter.setCamera(cam), c.camera);
  const camera = await page.evaluate(() => window.icutter.getCamera());
  const pixels = c.points.filter((p) => p).map((p) => project(camera, p)).filter((p) => p &&
    p[0] >= 0 && p[1] >= 0 && p[0] < camera.width && p[1] < camera.height);
  check(pixels.length >= 5, `${label}: stroke of ${pixels.length} points inside the view`);
  // Every k-th point (the ends kept): a mouse move costs a round trip to the browser.
  const k = Math.ceil(pixels.length / 24);
  const moves = pixels.filter((_, i) => i % k === 0 || i === pixels.length - 1);
  const before = (await state(page)).revision;
  const t0 = Date.now();
  await drawStroke(page, moves);
  const s = await state(page);
  const ms = Date.now() - t0;
  if (!check(s.pending && s.revision > before, `${label}: a pending cut came back`)) {
    console.log('  page error:', await page.evaluate(() => window.icutter.lastError()));
    return 0;
  }
  const part = await page.evaluate(() => window.icutter.pendingTriangles());
  const score = iou(part, c.truth);
  const shown = await page.evaluate(() => window.icutter.lastRoundTripMs());
  check(score >= MIN_IOU, `${label} "${c.name}": IoU ${score.toFixed(3)} >= ${MIN_IOU} ` +
    `(core alone ${c.core_iou.toFixed(3)}; cut ${s.pending.timings_ms.total.toFixed(1)} ms on the server, ` +
    `${shown.toFixed(0)} ms from the request to the cut shown, ${ms} ms with the mouse moves)`);
  check(await page.locator('#pending').isVisible() && /cut in/.test(await page.locator('#pending-info').innerText()),
    `${label}: the cut's time is shown`);
  const isolineText = await page.locator('#isoline-value').innerText();
  check(['averaged', 'naive'].includes(s.pending.field) && isolineText.includes(`of the ${s.pending.field} field`),
    `${label}: the field that made the cut is shown ("${isolineText}")`);
  return { score, moves, camera };
}

async function download(page, click) {
  const [d] = await Promise.all([page.waitForEvent('download'), click()]);
  const file = path.join(outDir, d.suggestedFilename());
  await d.saveAs(file);
  return file;
}

// The faces of an OBJ file, -1 when a line does not parse or a face names no vertex.
function objFaces(text) {
  let vertices = 0, faces = 0;
  for (const line of text.split('\n')) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'v') {
      if (w.length < 4 || !w.slice(1, 4).every((x) => Number.isFinite(Number(x)))) return -1;
      vertices += 1;
    } else if (w[0] === 'f') {
      const ids = w.slice(1).map((x) => Number(x.split('/')[0]));
      if (ids.length !== 3 || !ids.every((i) => Number.isInteger(i) && i >= 1 && i <= vertices)) return -1;
      faces += 1;
    }
  }
  return faces;
}

// On a pending cut: F flips and back, [ ] and the slider pick isolines, and a second
// stroke after orbiting away refines the cut.
async function pendingKeys(page, name, first, a) {
  let s;
  const pendingTriangles = (await state(page)).pending.triangles;
  await page.keyboard.press('f');
  s = await state(page);
  check(s.pending.flip && s.pending.triangles !== pendingTriangles, `${name}: F flips (${pendingTriangles} -> ${s.pending.triangles} triangles)`);
  await page.keyboard.press('f');
  s = await state(page);
  check(!s.pending.flip && s.pending.triangles === pendingTriangles, `${name}: F again flips back`);
  // Another isoline with the keys, then back with the slider.
  const chosen = s.pending.isoline;
  await page.keyboard.press(']');
  s = await state(page);
  const stepped = s.pending.isoline;
  if (stepped === chosen) await page.keyboard.press('[');
  s = await state(page);
  check(s.pending.isoline !== chosen, `${name}: [ ] pick another isoline (${chosen} -> ${s.pending.isoline})`);
  await page.locator('#isoline').fill(String(chosen));
  s = await state(page);
  check(s.pending.isoline === chosen && s.pending.triangles === pendingTriangles,
    `${name}: the slider goes back to isoline ${chosen}`);

  // A second Shift-stroke refines the same cut after turning the model: drawn in the new
  // view (the junction's points projected with the page's new camera), the other way round,
  // and both strokes go into one request, each with the view it was drawn in.
  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + 100, box.y + 100);
  await page.mouse.down();
  await page.mouse.move(box.x + 160, box.y + 110, { steps: 5 });
  await page.mouse.up();
  const turned = await page.evaluate(() => window.icutter.getCamera());
  check(!turned.view.every((v, i) => Math.abs(v - first.camera.view[i]) < 1e-6), `${name}: the drag turned the model`);
  const again = a.points.filter((p) => p).map((p) => project(turned, p)).filter((p) => p &&
    p[0] >= 0 && p[1] >= 0 && p[0] < turned.width && p[1] < turned.height);
  const k = Math.ceil(again.length / 24);
  await drawStroke(page, again.filter((_, i) => i % k === 0 || i === again.length - 1).reverse());
  s = await state(page);
  const refined = iou(await page.evaluate(() => window.icutter.pendingTriangles()), a.truth);
  check(s.pending && s.pending.strokes === 2 && s.pending.views === 2 && refined >= MIN_IOU,
    `${name}: a second stroke from another view refines the cut (2 strokes in ${s.pending && s.pending.views} ` +
    `views, IoU ${refined.toFixed(3)})`);
  check(s.pending && s.pending.turned.length === 1 && s.pending.turned[0] === 1,
    `${name}: the second stroke, drawn the other way round, was turned (${JSON.stringify(s.pending && s.pending.turned)})`);
  await page.screenshot({ path: path.join(outDir, `${name}-1-refined.png`) });
}

// full: every step; else the essential ones (stroke, IoU, accept, undo, redo, a second
// part, exports, reload, restart).
async function run(browser, name, meshArgs, fixture, full) {
  console.log(`\n== ${name}: ${fixture.cases.length} known parts, ${fixture.triangles} triangles`);
  const stateDir = fs.mkdtempSync(path.join(outDir, `state-${name}-`));
  let server = await serve([...meshArgs, '--state-dir', stateDir]);
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 }, acceptDownloads: true });
  page.on('pageerror', (e) => check(false, `${name}: no script error (${e.message})`));
  await page.goto(server.url);
  await page.waitForFunction(() => window.icutter && window.icutter.getState());
  let s = await state(page);
  check(s.mesh.triangles === fixture.triangles && s.parts.length === 1, `${name}: the mesh is shown, one part`);
  await page.screenshot({ path: path.join(outDir, `${name}-0-open.png`) });

  // An error: a stroke on empty space, shown on the page; the server goes on.
  await drawStroke(page, [[5, 5], [40, 8], [80, 10]]);
  await state(page);
  check(await page.locator('#error').isVisible() && /stroke/i.test(await page.locator('#error-text').innerText()),
    `${name}: a stroke off the mesh shows the server's error: "${await page.locator('#error-text').innerText()}"`);
  await page.click('#error-close');

  const [a, b] = fixture.cases;
  const first = await strokeCase(page, a, `${name} stroke 1`);
  await page.screenshot({ path: path.join(outDir, `${name}-1-pending.png`) });

  if (full) await pendingKeys(page, name, first, a);
  await page.keyboard.press('Enter');
  s = await state(page);
  check(s.parts.length === 2 && !s.pending, `${name}: Enter accepts: 2 parts`);
  const labels1 = await page.evaluate(() => window.icutter.triangleLabels());
  const part1 = labels1.flatMap((l, t) => (l === 1 ? [t] : []));
  check(iou(part1, a.truth) >= MIN_IOU, `${name}: accepted part 1 IoU ${iou(part1, a.truth).toFixed(3)}`);

  await page.keyboard.press('Control+z');
  s = await state(page);
  check(s.parts.length === 1 && s.pending, `${name}: Ctrl+Z undoes the accept (the cut is pending again)`);
  await page.keyboard.press('Control+Shift+z');
  s = await state(page);
  check(s.parts.length === 2 && !s.pending, `${name}: Ctrl+Shift+Z redoes it`);
  const labelsRedo = await page.evaluate(() => window.icutter.triangleLabels());
  check(labelsRedo.every((l, t) => l === labels1[t]), `${name}: redo gives the same labels`);

  await strokeCase(page, b, `${name} stroke 2`);
  if (full) {  // Esc discards; the same stroke again, then Enter.
    await page.keyboard.press('Escape');
    s = await state(page);
    check(!s.pending && s.parts.length === 2, `${name}: Esc discards the pending cut`);
    await strokeCase(page, b, `${name} stroke 2 again`);
  }
  await page.keyboard.press('Enter');
  s = await state(page);
  check(s.parts.length === 3, `${name}: second part accepted: 3 parts`);
  const labels2 = await page.evaluate(() => window.icutter.triangleLabels());
  const part2 = labels2.flatMap((l, t) => (l === 2 ? [t] : []));
  check(iou(part2, b.truth) >= MIN_IOU, `${name}: accepted part 2 IoU ${iou(part2, b.truth).toFixed(3)}`);

  // Rename and hide with the parts list.
  await page.locator('#parts li[data-label="1"] input.name').fill(a.name.replace(/\s+/g, '-'));
  await page.locator('#parts li[data-label="1"] input.name').press('Enter');
  s = await state(page);
  check(s.parts[1].name === a.name.replace(/\s+/g, '-'), `${name}: part 1 renamed "${s.parts[1].name}"`);
  await page.locator('#parts li[data-label="2"] input.visible').uncheck();
  s = await state(page);
  check(s.parts[2].visible === false, `${name}: part 2 hidden`);
  await page.screenshot({ path: path.join(outDir, `${name}-2-hidden.png`) });
  await page.locator('#parts li[data-label="2"] input.visible').check();
  s = await state(page);
  check(s.parts[2].visible === true, `${name}: part 2 shown again`);
  await page.evaluate(() => window.icutter.resetView());
  await page.evaluate(() => document.activeElement.blur());
  await page.screenshot({ path: path.join(outDir, `${name}-3-parts.png`) });

  // Exports: each part, the labels, the session.
  const exported = [];
  for (const part of s.parts) {
    const file = await download(page, () => page.locator(`#parts li[data-label="${part.label}"] button.export`).click());
    const faces = objFaces(fs.readFileSync(file, 'utf8'));
    check(faces === part.export_triangles && faces > 0, `${name}: part ${part.label} exported as ${path.basename(file)}: ${faces} faces`);
    exported.push(file);
  }
  const segFile = await download(page, () => page.click('#export-seg'));
  const seg = fs.readFileSync(segFile, 'utf8').trim().split('\n').map(Number);
  const counts = s.parts.map((p) => seg.filter((l) => l === p.label).length);
  check(seg.length === s.mesh.faces && counts.every((n, l) => n === s.parts[l].faces),
    `${name}: labels .seg has ${seg.length} faces, per label ${counts.join('/')}`);
  const sessionFile = await download(page, () => page.click('#export-session'));
  const session = JSON.parse(fs.readFileSync(sessionFile, 'utf8'));
  check(session.version === 1 && session.cuts.length === 2 && session.cuts[0].name === s.parts[1].name,
    `${name}: session file with 2 cuts`);

  // Reload: the same state from the server.
  await page.reload();
  await page.waitForFunction(() => window.icutter && window.icutter.getState());
  let r = await state(page);
  check(r.parts.length === 3 && r.parts[1].name === s.parts[1].name, `${name}: after a reload, 3 parts again`);
  // Restart the server on the same state folder: the autosave brings the session back.
  await stop(server);
  server = await serve([...meshArgs, '--state-dir', stateDir]);
  check(/resumed 2 cuts/.test(server.out), `${name}: the restarted server says it resumed 2 cuts`);
  await page.goto(server.url);
  await page.waitForFunction(() => window.icutter && window.icutter.getState());
  r = await state(page);
  const labelsAfter = await page.evaluate(() => window.icutter.triangleLabels());
  check(r.parts.length === 3 && r.parts[1].name === s.parts[1].name && labelsAfter.every((l, t) => l === labels2[t]),
    `${name}: after a server restart, the same 3 parts and labels`);

  if (!full) {
    await page.close();
    return { server, exported };
  }
  // Open a saved session again: clear, then the session file through the dialog.
  await page.click('#clear');
  r = await state(page);
  check(r.parts.length === 1, `${name}: Clear leaves one part`);
  await page.locator('#open-session').setInputFiles(sessionFile);
  await page.waitForFunction(() => window.icutter.getState().parts.length === 3, null, { timeout: 30000 });
  r = await state(page);
  check(r.parts.length === 3 && r.parts[1].name === s.parts[1].name, `${name}: the saved session opened again`);
  // Delete part 1 with its button (its faces go back to the rest), then undo that.
  await page.locator('#parts li[data-label="1"] button.delete').click();
  r = await state(page);
  check(r.parts.length === 2 && r.parts[1].name === s.parts[2].name, `${name}: × deletes part 1, part 2 stays`);
  await page.keyboard.press('Control+z');
  r = await state(page);
  check(r.parts.length === 3 && r.parts[1].name === s.parts[1].name, `${name}: Ctrl+Z brings part 1 back`);
  await page.close();
  return { server, exported };
}

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
});
const started = Date.now();
try {
  // The demo shape.
  const demoFixture = path.join(outDir, 'fixture-demo.json');
  execFileSync(fixtureBin, ['demo', demoFixture]);
  const demo = JSON.parse(fs.readFileSync(demoFixture, 'utf8'));
  // Two limbs: a leg and the head (any two of the built-in cuts whose part is known).
  demo.cases = [demo.cases[0], demo.cases[demo.cases.length > 4 ? 4 : 1]];
  const { server, exported } = await run(browser, 'demo', [], demo, true);

  // Open a mesh with the file dialog (an exported part), with the progress indicator.
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
  await page.goto(server.url);
  await page.waitForFunction(() => window.icutter && window.icutter.getState());
  await page.evaluate(() => {
    const progress = document.getElementById('progress');
    window.sawProgress = false;
    new MutationObserver(() => { if (!progress.hidden) window.sawProgress = true; }).observe(progress, { attributes: true });
  });
  await page.locator('#open-mesh').setInputFiles(exported[1]);
  await page.waitForFunction(() => window.icutter.getState().mesh.name.endsWith('.obj'), null, { timeout: 60000 });
  const opened = await state(page);
  const faces = objFaces(fs.readFileSync(exported[1], 'utf8'));
  check(opened.mesh.faces === faces && opened.parts.length === 1,
    `demo: opened ${opened.mesh.name} with the file dialog: ${opened.mesh.faces} faces`);
  check(await page.evaluate(() => window.sawProgress && document.getElementById('progress').hidden),
    'demo: the progress indicator showed while it opened, and went away');
  await page.screenshot({ path: path.join(outDir, 'demo-4-opened.png') });
  // Drag and drop on the view: the exported part 2 as a mesh.
  const dropped = fs.readFileSync(exported[2], 'utf8');
  const transfer = await page.evaluateHandle((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'dropped.obj'));
    return dt;
  }, dropped);
  await page.dispatchEvent('#view', 'dragenter', { dataTransfer: transfer });
  await page.dispatchEvent('#view', 'drop', { dataTransfer: transfer });
  await page.waitForFunction(() => window.icutter.getState().mesh.name === 'dropped.obj', null, { timeout: 60000 });
  const afterDrop = await state(page);
  check(afterDrop.mesh.faces === objFaces(dropped), `demo: a mesh dropped on the view opens: ${afterDrop.mesh.faces} faces`);
  // A file that is not a mesh: a 4xx shown on the page.
  const bad = path.join(outDir, 'broken.off');
  fs.writeFileSync(bad, 'OFF\n3 1 0\n0 0 0\n1 0\n');
  await page.locator('#open-mesh').setInputFiles(bad);
  await page.waitForSelector('#error:not([hidden])', { timeout: 30000 });
  check(/cannot open broken.off/.test(await page.locator('#error-text').innerText()),
    `demo: a broken upload is refused on the page: "${await page.locator('#error-text').innerText()}"`);
  await page.close();
  await stop(server);

  // With a token (what a --host beyond loopback requires): the page without it gets 401;
  // the printed address (?token=) sets the cookie, leaves the address bar clean, and the
  // page then reads and writes as usual.
  {
    const token = 'feedface'.repeat(4);
    const tokenServer = await serve(['--token', token, '--no-autosave']);
    const context = await browser.newContext({ viewport: { width: 1200, height: 800 } });
    const tokenPage = await context.newPage();
    const refused = await tokenPage.goto(tokenServer.url);
    check(refused.status() === 401, `token: the page without the token gets ${refused.status()}`);
    await tokenPage.goto(`${tokenServer.url}?token=${token}`);
    await tokenPage.waitForFunction(() => window.icutter && window.icutter.getState(), null, { timeout: 60000 });
    check(!tokenPage.url().includes('token'), `token: the address bar no longer shows it (${tokenPage.url()})`);
    const cookies = await context.cookies();
    check(cookies.some((c) => c.name.startsWith('icutter_token_') && c.httpOnly && c.sameSite === 'Strict'),
      'token: kept in an HttpOnly, SameSite=Strict cookie');
    const wrote = await tokenPage.evaluate(async () => (await fetch('/api/undo', {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: '{}' })).status);
    check(wrote === 200, `token: the page writes with its cookie (${wrote})`);
    await context.close();
    await stop(tokenServer);
  }

  // A real mesh: PSB teddy 161, human segmentation 0.
  const off = path.join(dataDir, 'psb/off/161.off'), segPath = path.join(dataDir, 'psb/seg/161/161_0.seg');
  if (!fs.existsSync(off) || !fs.existsSync(segPath)) {
    console.log(`skipped: the real-mesh run needs ${off} and ${segPath} (set ICUTTER_DATA)`);
  } else {
    const realFixture = path.join(outDir, 'fixture-psb161.json');
    execFileSync(fixtureBin, ['mesh', off, segPath, '2', realFixture]);
    const real = JSON.parse(fs.readFileSync(realFixture, 'utf8'));
    const { server: s2 } = await run(browser, 'psb161', [off], real, false);
    await stop(s2);
  }
} catch (e) {
  check(false, `no exception (${e.stack})`);
} finally {
  await browser.close();
}
console.log(`\n${failures ? `${failures} FAILED` : 'all passed'} in ${((Date.now() - started) / 1000).toFixed(1)} s; screenshots in ${outDir}`);
process.exit(failures ? 1 : 0);
