// The studio in a real browser (Debian's chromium driven by playwright-core):
// open a mesh through the file input, wait for the skeleton, move the alpha
// slider and see the joint count change, click a limb tip, pose a joint with
// the gizmo, download the GLB and validate it, upload garbage and see the
// error; no console error. Then the round trip of a slider on a large mesh
// (measured and printed against the 0.5 s goal, not asserted), and the
// screenshots of docs/studio.md.
//
// Usage: node scripts/studio_browser.mjs URL MESH LARGE_MESH SHOTS_DIR
//   URL: a running `reebrig serve`; MESH: a character (the fox);
//   LARGE_MESH: a mesh of about 50k vertices (the latency measure);
//   SHOTS_DIR: where studio-weights.png and studio-pose.png are written.
// Prints one line per check and 'N passed, N failed'; exits 1 on a failure.
import { chromium } from 'playwright-core';
import validator from 'gltf-validator';
import { readFile, rm } from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';

const [url, mesh, large, shots] = process.argv.slice(2);
if (!shots) {
  console.error('usage: node studio_browser.mjs URL MESH LARGE_MESH SHOTS_DIR');
  process.exit(2);
}
const ROUND_TRIP_GOAL = 0.5;
let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) passed += 1; else failed += 1;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const page = await browser.newPage({ viewport: { width: 1100, height: 860 }, acceptDownloads: true });
const consoleErrors = [];
let expectRefusal = false;
page.on('console', (m) => {
  if (m.type() !== 'error') return;
  // The browser reports the answer refusing the garbage file: expected.
  if (expectRefusal && /status of 400/.test(m.text())) return;
  consoleErrors.push(m.text());
});
page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));

const studio = (expr, arg) => page.evaluate(expr, arg);
const rigs = () => studio(() => window.reebrigStudio.rigs);
async function waitRigged(after, timeout = 120000) {
  await page.waitForFunction((n) => window.reebrigStudio.rigs > n
    && document.querySelector('[data-testid=status]').textContent === 'idle', after, { timeout });
}
const jointCount = async () => Number(await page.getByTestId('joint-count').textContent());

try {
  await page.goto(url);
  check((await page.getByTestId('status').textContent()) === 'idle', 'the page opens idle');

  // Open the character: rigged with the defaults, no extra click.
  await page.getByTestId('file-input').setInputFiles(mesh);
  await waitRigged(0);
  const n0 = await jointCount();
  const rigJoints = await studio(() => window.reebrigStudio.rig.joints.length);
  check(n0 > 3 && n0 === rigJoints, `${path.basename(mesh)} rigged: ${n0} joints shown, ${rigJoints} in the rig`);

  // The alpha slider: the joint count changes.
  let changed = null;
  for (const a of ['0.3', '0.2', '0.1', '0.05']) {
    const before = await rigs();
    await page.getByTestId('alpha').fill(a);
    await waitRigged(before);
    const n = await jointCount();
    if (n !== n0) { changed = [a, n]; break; }
  }
  check(changed !== null, `alpha moved: ${changed ? `${n0} -> ${changed[1]} joints at alpha ${changed[0]}` : 'the joint count never changed'}`);
  await page.locator('#alpha-auto').check();
  await waitRigged(await rigs() - 1);

  // A limb tip clicked on the mesh: sent as features, the rig follows.
  await page.getByTestId('mode-tips').check();
  const target = await studio(() => {
    const v = window.reebrigStudio.view;
    const n = v.skinned.geometry.attributes.position.count;
    // The vertex drawn nearest to the viewer, near the middle of the mesh.
    let best = null;
    for (let i = 0; i < n; i += 7) {
      const s = v.vertexOnScreen(i);
      if (!best || s.z < best.z) best = { ...s, i };
    }
    return best;
  });
  let before = await rigs();
  await page.mouse.click(target.x, target.y);
  await waitRigged(before);
  const sent = await studio(() => window.reebrigStudio.options().features || []);
  const stages = await studio(() => window.reebrigStudio.rig.stages);
  check(sent.length > 0 && stages.includes('field'), `a tip clicked: features [${sent.join(', ')}] sent, the field solved again`);
  await page.getByTestId('clear-marks').click();
  await waitRigged(before + 1);

  // Joint weights: the screenshot.
  const joint = await studio(() => {
    const r = window.reebrigStudio.rig;
    // A joint with a parent and a child: a limb's middle.
    const kids = r.joints.map(() => 0);
    r.joints.forEach((j) => { if (j.parent !== null) kids[j.parent] += 1; });
    const mid = r.joints.map((j, i) => (j.parent !== null && kids[i] === 1 && r.joints[j.parent].parent !== null ? i : -1)).filter((i) => i >= 0);
    // Of the nearer half (in sight), the one that moves the most vertices.
    const v = window.reebrigStudio.view;
    mid.sort((a, b) => v.jointOnScreen(a).z - v.jointOnScreen(b).z);
    const near = mid.slice(0, Math.max(1, Math.ceil(mid.length / 2)));
    const count = r.joints.map(() => 0);
    r.weights.indices.forEach((ix, k) => ix.forEach((j, c) => { if (r.weights.weights[k][c] > 0.5) count[j] += 1; }));
    near.sort((a, b) => count[b] - count[a]);
    return near.length ? near[0] : 0;
  });
  await page.getByTestId('colour').selectOption('weights');
  await page.getByTestId('joint').selectOption(String(joint));
  await studio(() => { document.getElementById('panel').scrollTop = 0; });
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(shots, 'studio-weights.png') });
  check(true, `screenshot by the weights of joint ${joint}`);

  // Pose: a click on the joint, a drag on its gizmo bends the mesh.
  await page.getByTestId('mode-pose').check();
  const probe = () => studio(() => {
    const v = window.reebrigStudio.view;
    const n = v.skinned.geometry.attributes.position.count;
    const out = [];
    for (let i = 0; i < n; i += 3) { const p = v.vertexWorld(i); out.push(p.x, p.y, p.z); }
    return out;
  });
  const rest = await probe();
  const at = await studio((j) => window.reebrigStudio.view.jointOnScreen(j), joint);
  await page.mouse.click(at.x, at.y);
  const picked = await studio(() => window.reebrigStudio.view.picked);
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(at.x + 6 * k, at.y + 4 * k);
  await page.mouse.up();
  const posed = await probe();
  let moved = 0;
  let most = 0;
  for (let i = 0; i < rest.length; i += 3) {
    const d = Math.hypot(posed[i] - rest[i], posed[i + 1] - rest[i + 1], posed[i + 2] - rest[i + 2]);
    if (d > 1e-6) moved += 1;
    most = Math.max(most, d);
  }
  check(picked === joint && moved > 0, `joint ${joint} picked (${picked}) and dragged: ${moved} of ${rest.length / 3} vertices sampled moved (at most ${most.toPrecision(3)})`);
  // The screenshot of a clearly bent pose: the same joint turned by 50 degrees.
  await page.getByTestId('rest-pose').click();
  await studio((j) => window.reebrigStudio.view.rotate(j, 'z', 50), joint);
  await page.getByTestId('colour').selectOption('plain');
  await studio(() => { document.getElementById('panel').scrollTop = 0; });
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(shots, 'studio-pose.png') });
  check(true, 'screenshot in a bent pose');

  // The field colouring fetches the field.
  await page.getByTestId('colour').selectOption('field');
  await page.waitForFunction(() => document.querySelector('[data-testid=status]').textContent === 'idle');
  check(!(await page.locator('#error').isVisible()), 'the mesh coloured by the field');

  // Download the GLB and validate it.
  const [download] = await Promise.all([page.waitForEvent('download'), page.getByTestId('download-glb').click()]);
  const file = path.join(os.tmpdir(), `studio-download-${process.pid}.glb`);
  await download.saveAs(file);
  const report = await validator.validateBytes(new Uint8Array(await readFile(file)), { uri: 'studio.glb', maxIssues: 0 });
  await rm(file, { force: true });
  check(report.issues.numErrors === 0 && report.issues.numWarnings === 0,
    `the GLB downloaded (${download.suggestedFilename()}): ${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings`);

  // Garbage: the server's words on the page.
  expectRefusal = true;
  await page.getByTestId('file-input').setInputFiles({ name: 'junk.obj', mimeType: 'text/plain', buffer: Buffer.from('this is not a mesh\n') });
  await page.waitForFunction(() => document.querySelector('[data-testid=status]').textContent.startsWith('error'));
  const shown = await page.locator('#error').textContent();
  check(/junk\.obj/.test(shown), `garbage refused in words: ${shown.trim()}`);
  expectRefusal = false;

  // The round trip of a slider on a large mesh.
  before = await rigs();
  await page.getByTestId('file-input').setInputFiles(large);
  await waitRigged(before, 300000);
  const vertices = await studio(() => window.reebrigStudio.rig.weights.indices.length);
  const times = [];
  const server = [];
  for (const b of ['0.02', '0.03', '0.04', '0.05', '0.06']) {
    before = await rigs();
    await page.getByTestId('beta').fill(b);
    await waitRigged(before);
    times.push(await studio(() => window.reebrigStudio.roundTrip));
    server.push(await studio(() => window.reebrigStudio.rig.seconds));
    const p = await studio(() => window.reebrigStudio.phases);
    console.log(`  beta ${b}: ${times[times.length - 1].toFixed(3)} s = answer ${p.rig.toFixed(3)} + GLB ${p.glb.toFixed(3)} + view ${p.show.toFixed(3)}`);
  }
  times.sort((a, b) => a - b);
  server.sort((a, b) => a - b);
  const median = times[2];
  console.log(`round trip on ${path.basename(large)} (${vertices} vertices), beta moved 5 times: `
    + `median ${median.toFixed(3)} s, max ${times[4].toFixed(3)} s; in the pipeline: median ${server[2].toFixed(3)} s`);
  // A measurement, not a check: a timed assertion fails on a busy machine.
  console.log(`goal: a round trip under ${ROUND_TRIP_GOAL} s: ${median < ROUND_TRIP_GOAL ? 'met' : 'NOT met'} on this run`);
} catch (e) {
  check(false, `the browser test stopped: ${e.message}`);
}
check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? `: ${consoleErrors.join(' | ')}` : ''}`);
await browser.close();
console.log(`studio browser test: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
