#!/usr/bin/env node
// Drives Debian's chromium (headless, through playwright-core, which downloads no browser)
// against a running `retroanim view`: selects animations in the page, sets times, reads every
// joint's world position out of the three.js scene, presses the keyboard shortcuts, takes
// screenshots and drops a file. Prints one line:
//   VIEWER_RESULT {"clips": [{"character", "anim", "samples": [{"time", "joints": {ID: [x, y, z]}}]}],
//                  "keys": {...}, "dropError": "...", "pageErrors": [...]}
// Usage: node check.mjs PLAN.json   (run `npm ci` in this folder first)
//   PLAN: {"url", "clips": [{"character": INDEX, "anim": ID, "times": [...]}],
//          "screenshot": PNG, "canvasShot": PNG, "screenshotTime", "pin": BONE_ID,
//          "drop": {"name", "path"}}
import fs from 'fs';
import os from 'os';
import path from 'path';

let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (e) {
  console.error('playwright-core is not installed: run `npm ci` in tests/viewer (or .ci/install-deps.sh)');
  process.exit(2);
}

const plan = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(executablePath)) {
  console.error(`${executablePath} is missing: install Debian's chromium (.ci/install-deps.sh)`);
  process.exit(2);
}
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'retroanim-view-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath,
  headless: true,
  viewport: { width: 1280, height: 800 },
  args: [
    '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    // WebGL on the CPU (no GPU here).
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  ],
});
const result = { clips: [], pageErrors: [] };
try {
  const page = context.pages()[0] || (await context.newPage());
  page.on('pageerror', (e) => result.pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') result.pageErrors.push('console: ' + m.text()); });
  await page.goto(plan.url);
  await page.waitForFunction(() => window.__retroanim && window.__retroanim.listed > 0, null, { timeout: 30000 });

  const waitLoaded = async (n) => page.waitForFunction(
    (k) => window.__retroanim.loaded >= k && window.__retroanim.loading === 0, n, { timeout: 30000 });
  let loaded = 0;
  for (const clip of plan.clips) {
    // Through the list, as a user picks it.
    await page.click(`button[data-character="${clip.character}"][data-anim="${clip.anim}"]`);
    loaded += 1;
    await waitLoaded(loaded);
    const samples = [];
    for (const t of clip.times) {
      const joints = await page.evaluate((tt) => { window.__retroanim.setTime(tt); return window.__retroanim.joints(); }, t);
      samples.push({ time: t, joints });
    }
    result.clips.push({ character: clip.character, anim: clip.anim, samples });
  }

  // Keyboard: space plays (time moves), space pauses, arrows step one frame.
  const hook = (expr) => page.evaluate(expr);
  await page.evaluate(() => window.__retroanim.setTime(0));
  await page.locator('#stage').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('Space');
  const playing = await hook(() => window.__retroanim.playing);
  await page.waitForFunction(() => window.__retroanim.time > 0, null, { timeout: 10000 });
  await page.keyboard.press('Space');
  const paused = !(await hook(() => window.__retroanim.playing));
  await page.evaluate(() => window.__retroanim.setTime(0));
  await page.keyboard.press('ArrowRight');
  const afterRight = await hook(() => window.__retroanim.time);
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowLeft');
  const afterLeft = await hook(() => window.__retroanim.time);
  const clock = await page.locator('#clock').textContent();
  result.keys = { playing, paused, afterRight, afterLeft, clock };

  const frames = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const mid = plan.screenshotTime ?? 0;
  // The README picture: everything on, one joint pinned.
  await page.evaluate((t) => window.__retroanim.setTime(t), mid);
  if (plan.pin !== undefined) await page.evaluate((id) => window.__retroanim.pin(id), plan.pin);
  await frames();
  await page.screenshot({ path: plan.screenshot });
  // The model alone: grid and skeleton off through their checkboxes, pin dropped.
  await page.evaluate(() => window.__retroanim.pin(null));
  await page.click('#grid');
  await page.click('#skeleton');
  await frames();
  await page.locator('#viewport canvas').screenshot({ path: plan.canvasShot });
  result.toggles = await page.evaluate(() => ({
    grid: document.getElementById('grid').checked, skeleton: document.getElementById('skeleton').checked,
  }));

  // A malformed file dropped on the page: the server's one-line error appears.
  const errorShown = page.waitForFunction(() => !document.getElementById('error').hidden, null, { timeout: 20000 });
  await page.evaluate(({ name, base64 }) => {
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    const dt = new DataTransfer();
    dt.items.add(new File([bytes], name));
    document.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, { name: plan.drop.name, base64: fs.readFileSync(plan.drop.path).toString('base64') });
  await errorShown;
  result.dropError = await page.locator('#error-text').textContent();
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
console.log('VIEWER_RESULT ' + JSON.stringify(result));
