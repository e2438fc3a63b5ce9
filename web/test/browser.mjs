// The browser test: loads the served visualiser (web/dist/) in headless Chromium (software WebGL).
// 1. Desktop, 1280 x 800, network throttled to 20 Mbit/s: times navigation -> first frame, waits
//    until the app has stepped, screenshots, checks the canvas shows the scene.
// 2. The same page at 1024 x 768: screenshot.
// 3. A phone, 390 x 844 with touch: screenshot, then a pinch and a one-finger drag must reach the
//    scene's view (the app logs the view after each gesture).
// 4. Compare mode (`?compare=orca,sarl,sac,none&seed=1003`): 4 panes open and step; screenshot.
//    The policies' models were not fetched for part 1's first frame, and are fetched now.
// 4b. The same with SAC's weights answered 404, and with SARL's damaged: no compare mode, a
//    notice naming the file, and no endless waiting.
// 5. A lesson link (`?lesson=5`) among hostile query values: the lesson opens, each value ignored
//    is named in a notice.
// 6. A link with state (policy, crowd, scenario, visibility, case, speed, step) opens that state,
//    the address is rewritten to the view's link, and key G downloads the episode's GIF.
// 7. "Load ONNX policy...": the shipped example (assets/models/onnx/straight-up.onnx) picked through
//    the page's file input is loaded and chosen, the robot steps on and the address names it; a
//    damaged file dropped on the page is refused, naming it; the example dropped loads again.
// 8. The measure is part of a link: lesson 1 on reach, then on map_exact. The lone walker is yellow
//    (the top) on reach and not on map_exact, and the watched human's 33 held actions are drawn.
// 9. A scenario with walls (`?scenario=doorway`): its walls are drawn.
// Throughout: no console error or warning (but the refusal part 7 asks for), no panic, no build-machine path in any log line.
// 1b. With GZIP_URL (the same folder from a gzip-only host, as GitHub Pages): the first frame and
//    the bytes transferred again, beside part 1's (brotli where the host serves it).
// Usage: node browser.mjs URL SCREENSHOT_FOLDER   (env FIRST_FRAME_LIMIT_S, default 8;
// COMPARE_LIMIT_MS, default 120; THROTTLE_MBIT, default 20, 0 = no throttling; GZIP_URL)
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import fs from 'node:fs';
import path from 'node:path';

const [url, docs = '.'] = process.argv.slice(2);
// The goal is 3 s; bevy + egui alone are 4.7 MB gzipped (1.9 s at 20 Mbit/s) and this build comes
// in at about 5 s, so the test fails past 8 s (a regression) and says when the goal is missed.
const firstFrameGoal = 3;
const firstFrameLimit = Number(process.env.FIRST_FRAME_LIMIT_S || 8);
// Compare mode's goal is 8 ms of simulation + scoring per frame. A timing on a shared CI machine,
// in software WebGL, is not a benchmark, so the test says when the goal is missed and fails only
// past a regression limit. The worst report window while the panes step is taken: 40-44 ms here
// (2026-12-24, 2 cores; each frame one step of 4 panes, the exact measures scored). Windows of 60
// frames, as the app reported before, mostly held frames after the panes' episodes had ended,
// which is why 6-11 ms had been seen.
const compareGoalMs = 8;
const compareLimitMs = Number(process.env.COMPARE_LIMIT_MS || 120);
const mbit = Number(process.env.THROTTLE_MBIT ?? 20);
const timeoutMs = Number(process.env.BROWSER_TIMEOUT_MS || 300000);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist',
    '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
    '--disable-sync'],
});

const failures = [];
const expectedWarnings = []; // warnings a part provokes on purpose
const problems = []; // console errors, warnings, panics, machine paths
// A build machine's paths: the cargo registry, home folders, a checkout's absolute path.
const machinePath = /(\/root\/|\/home\/|\/Users\/|registry\/src\/|\/\.cargo\/|\/work\/)/;

/// Opens `url` in a new page and follows the app's log lines.
async function open(options, { throttle = false, url: at = url } = {}) {
  const context = await browser.newContext(options);
  const page = await context.newPage();
  const state = { frames: 0, step: 0, frameMs: null, simulationMs: null, firstFrameAt: null, views: [], log: [] };
  page.on('console', (m) => {
    const text = m.text();
    state.log.push(text);
    const expected = m.type() === 'warning' && expectedWarnings.some((w) => w.test(text));
    if (!expected && (m.type() === 'error' || m.type() === 'warning' || /panicked/.test(text))) problems.push(`${m.type()}: ${text}`);
    if (machinePath.test(text)) problems.push(`a build-machine path in the log: ${text}`);
    if (/empowernav first frame/.test(text) && state.firstFrameAt === null) state.firstFrameAt = Date.now();
    const f = text.match(/empowernav frame (\d+) \(mean frame ([\d.]+) ms, of it simulation \+ scoring ([\d.]+) ms\), simulation step (\d+)/);
    if (f) { state.frames = +f[1]; state.frameMs = +f[2]; state.simulationMs = +f[3]; state.step = +f[4]; }
    const c = text.match(/empowernav compare: (\d+) panes, step (\d+)/);
    if (c) {
      // The frame line comes just before: while the panes still step, it measures their work.
      if (state.compareStep !== undefined && +c[2] > state.compareStep) (state.compareSimulationMs ||= []).push(state.simulationMs);
      state.comparePanes = +c[1]; state.compareStep = +c[2];
    }
    const v = text.match(/empowernav view centre \((-?[\d.]+), (-?[\d.]+)\) zoom ([\d.]+)/);
    if (v) state.views.push({ x: +v[1], y: +v[2], zoom: +v[3] });
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e}`));
  page.on('response', (r) => { if (r.url().endsWith('.wasm')) state.moduleEncoding = r.headers()['content-encoding'] ?? 'none'; });
  if (throttle && mbit > 0) {
    const cdp = await context.newCDPSession(page);
    await cdp.send('Network.enable');
    await cdp.send('Network.emulateNetworkConditions', {
      offline: false, latency: 20, downloadThroughput: mbit * 1e6 / 8, uploadThroughput: 5e6 / 8,
    });
  }
  state.navigatedAt = Date.now();
  await page.goto(at);
  return { context, page, state };
}

async function waitFor(state, predicate, what) {
  const deadline = Date.now() + timeoutMs;
  while (!predicate() && Date.now() < deadline && problems.length === 0) await new Promise((r) => setTimeout(r, 200));
  if (!predicate()) failures.push(`${what} (frames ${state.frames}, step ${state.step})`);
}

/// Screenshots the page into the screenshot folder and checks it shows a scene with agents.
async function shot(page, name) {
  const file = path.join(docs, name);
  await page.screenshot({ path: file });
  const png = PNG.sync.read(fs.readFileSync(file));
  const colours = new Set();
  let robot = 0, coloured = 0;
  for (let i = 0; i < png.data.length; i += 4) {
    const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
    colours.add((r << 16) | (g << 8) | b);
    // The robot's blue (0.12, 0.47, 0.85): opaque, or pale when invisible to the humans.
    const near = (c) => Math.abs(r - c[0]) < 20 && Math.abs(g - c[1]) < 20 && Math.abs(b - c[2]) < 20;
    if (near([31, 120, 217]) || near([149, 189, 230])) robot++;
    // Saturated pixels: agents, the legend, the plots (the background and panels are grey).
    if (Math.max(r, g, b) - Math.min(r, g, b) > 80) coloured++;
  }
  const check = { file, width: png.width, height: png.height, colours: colours.size, robot, coloured };
  if (colours.size < 50) failures.push(`${name}: the page looks blank`);
  if (robot < 30) failures.push(`${name}: no robot drawn`);
  if (coloured < 300) failures.push(`${name}: no agents drawn`);
  return check;
}

// What the page downloaded until now (transferSize: compressed bytes and headers) and how the
// module came (its Content-Encoding).
async function transfer(page, state) {
  const bytes = await page.evaluate(() => performance.getEntriesByType('navigation').concat(performance.getEntriesByType('resource'))
    .reduce((sum, e) => sum + (e.transferSize || 0), 0));
  return { bytes, encoding: state.moduleEncoding ?? 'none' };
}
// The policies' model files the page has fetched (data/models/sarl/..., data/models/sac/...).
const policyModels = (page) => page.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name)
  .filter((n) => /\/data\/models\/(sarl|sac)\//.test(n)).map((n) => n.replace(/.*\/data\//, '')).sort());
const describe = (t) => `${t.bytes} bytes transferred (${(t.bytes / 1048576).toFixed(2)} MiB), the module as ${t.encoding}`;
// The goal for the transfer with brotli.
const transferGoal = 4 * 1048576;

const result = {};
// Each part's wall time, printed as it ends (the test is most of a warm CI run: docs/CI.md).
const started = Date.now();
let partStart = started;
const partDone = (part) => {
  const now = Date.now();
  console.log(`part ${part} took ${((now - partStart) / 1000).toFixed(1)} s (${((now - started) / 1000).toFixed(1)} s in all)`);
  partStart = now;
};
// 1. Desktop at 20 Mbit/s.
{
  const { context, page, state } = await open({ viewport: { width: 1280, height: 800 } }, { throttle: true });
  await waitFor(state, () => state.firstFrameAt !== null, 'no first frame');
  result.firstFrameSeconds = state.firstFrameAt ? (state.firstFrameAt - state.navigatedAt) / 1000 : null;
  result.transfer = await transfer(page, state);
  console.log(`first frame ${result.firstFrameSeconds} s after navigation (${mbit > 0 ? `${mbit} Mbit/s, 20 ms latency` : 'not throttled'}), ${describe(result.transfer)}`);
  if (result.transfer.bytes > transferGoal) {
    console.log(`the download misses the ${(transferGoal / 1048576).toFixed(0)} MiB goal by ${((result.transfer.bytes - transferGoal) / 1048576).toFixed(2)} MiB`);
  }
  if (result.firstFrameSeconds !== null && result.firstFrameSeconds > firstFrameGoal) {
    console.log(`the first frame misses the ${firstFrameGoal} s goal by ${(result.firstFrameSeconds - firstFrameGoal).toFixed(2)} s`);
  }
  if (result.firstFrameSeconds !== null && result.firstFrameSeconds > firstFrameLimit) {
    failures.push(`the first frame came ${result.firstFrameSeconds} s after navigation (limit ${firstFrameLimit} s)`);
  }
  const loading = await page.locator('#loading').count();
  if (loading) failures.push('the loading indicator is still shown after the first frame');
  // The policies' models come only when a view needs them (part 4 checks that they then do).
  result.policyModelsAtStart = await policyModels(page);
  if (result.policyModelsAtStart.length) failures.push(`the policies' models were fetched at start: ${result.policyModelsAtStart}`);
  await waitFor(state, () => state.frames >= 10 && state.step >= 1, 'the app did not report 10 frames and a step');
  result.desktop = { ...(await shot(page, 'screenshot-browser-1280x800.png')), frameMs: state.frameMs, simulationMs: state.simulationMs };
  // 2. The same page resized.
  await page.setViewportSize({ width: 1024, height: 768 });
  const after = state.frames;
  await waitFor(state, () => state.frames >= after + 10, 'no frames after resizing to 1024 x 768');
  result.medium = await shot(page, 'screenshot-browser-1024x768.png');
  await context.close();
}
partDone('1');
// 1b. The first frame from a host that sends gzip only (GitHub Pages): a second server, GZIP_URL.
if (process.env.GZIP_URL) {
  const { context, page, state } = await open({ viewport: { width: 1280, height: 800 } }, { throttle: true, url: process.env.GZIP_URL });
  await waitFor(state, () => state.firstFrameAt !== null, 'no first frame from the gzip-only host');
  const seconds = state.firstFrameAt ? (state.firstFrameAt - state.navigatedAt) / 1000 : null;
  result.gzipOnly = { firstFrameSeconds: seconds, transfer: await transfer(page, state) };
  console.log(`first frame ${seconds} s after navigation from a gzip-only host, ${describe(result.gzipOnly.transfer)}`);
  if (seconds !== null && seconds > firstFrameLimit) failures.push(`gzip only: the first frame came ${seconds} s after navigation (limit ${firstFrameLimit} s)`);
  if (result.gzipOnly.transfer.encoding !== 'gzip') failures.push(`the gzip-only host sent the module as ${result.gzipOnly.transfer.encoding}`);
  await context.close();
}
partDone('1b');
// 3. A phone.
{
  const phone = { viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true, deviceScaleFactor: 2 };
  const { context, page, state } = await open(phone);
  await waitFor(state, () => state.frames >= 10 && state.step >= 1, 'the phone page did not report 10 frames and a step');
  result.phone = await shot(page, 'screenshot-browser-390x844.png');
  const cdp = await context.newCDPSession(page);
  const touch = (type, points) => cdp.send('Input.dispatchTouchEvent', {
    type, touchPoints: points.map(([x, y], id) => ({ x, y, id, radiusX: 4, radiusY: 4, force: 1 })),
  });
  const pause = () => new Promise((r) => setTimeout(r, 120));
  // The scene is the upper part of the page, under the top bar.
  const [cx, cy] = [195, 300];
  // Pinch out: two fingers spread from 40 px to 200 px apart.
  await touch('touchStart', [[cx - 20, cy], [cx + 20, cy]]);
  await pause();
  for (let k = 1; k <= 8; k++) {
    await touch('touchMove', [[cx - 20 - 10 * k, cy], [cx + 20 + 10 * k, cy]]);
    await pause();
  }
  await touch('touchEnd', []);
  await waitFor(state, () => state.views.length >= 1, 'a pinch did not reach the scene view');
  // One finger drags 120 px to the right.
  await pause();
  await touch('touchStart', [[cx, cy + 60]]);
  await pause();
  for (let k = 1; k <= 6; k++) {
    await touch('touchMove', [[cx + 20 * k, cy + 60]]);
    await pause();
  }
  await touch('touchEnd', []);
  await waitFor(state, () => state.views.length >= 2, 'a drag did not reach the scene view');
  const [pinch, drag] = state.views;
  result.touch = { pinch, drag };
  if (pinch && !(pinch.zoom > 1.5)) failures.push(`a pinch out did not zoom in (zoom ${pinch.zoom})`);
  if (pinch && drag && !(drag.x < pinch.x - 0.1)) failures.push(`a drag to the right did not pan the scene right (${JSON.stringify(result.touch)})`);
  await context.close();
}
partDone('3');
// 4. Compare mode from the page's query: 4 panes stepping together.
{
  const sep = url.includes('?') ? '&' : '?';
  const { context, page, state } = await open({ viewport: { width: 1280, height: 800 } }, { url: `${url}${sep}compare=orca,sarl,sac,none&seed=1003` });
  // Two reports while the panes step, for their timing (the app reports every 60 frames or 2 s).
  await waitFor(state, () => state.frames >= 10 && state.compareStep >= 4 && (state.compareSimulationMs || []).length >= 2,
    'compare mode did not open and step');
  if (state.comparePanes !== 4) failures.push(`compare mode shows ${state.comparePanes} panes, not 4`);
  const stepping = state.compareSimulationMs || [];
  const worst = stepping.length ? Math.max(...stepping) : null;
  console.log(`compare mode, 4 panes x 5 humans: simulation + scoring ${worst} ms per frame at most (of ${stepping.length} reports while stepping; goal ${compareGoalMs} ms)`);
  if (worst !== null && worst > compareGoalMs) console.log(`compare mode misses the ${compareGoalMs} ms goal by ${(worst - compareGoalMs).toFixed(2)} ms`);
  if (worst !== null && worst > compareLimitMs) failures.push(`compare mode takes ${worst} ms of simulation + scoring per frame (limit ${compareLimitMs} ms)`);
  result.compare = { ...(await shot(page, 'screenshot-browser-compare.png')), frameMs: state.frameMs, simulationMsWhileStepping: stepping, step: state.compareStep };
  const fetched = await policyModels(page);
  for (const file of ['models/sac/actor.bpk', 'models/sarl/model.bpk']) {
    if (!fetched.includes(file)) failures.push(`compare mode with SARL and SAC did not fetch ${file} (fetched: ${fetched})`);
  }
  await context.close();
}
partDone('4');
// 4b. A policy's model the host cannot give: answered 404 (SAC's), or damaged (SARL's, refused by
//     its digest). The link's compare mode does not open, a notice names the file, and the page
//     waits for the download once (not again and again).
async function withBrokenModel(file, answer, panes, notice) {
  const sep = url.includes('?') ? '&' : '?';
  const context = await browser.newContext({ viewport: { width: 1024, height: 768 } });
  await context.route(`**/data/models/${file}*`, (route) => route.fulfill(answer));
  const page = await context.newPage();
  const log = [];
  page.on('console', (m) => log.push(m.text()));
  page.on('pageerror', (e) => problems.push(`page error: ${e}`));
  await page.goto(`${url}${sep}compare=${panes}`);
  const deadline = Date.now() + timeoutMs;
  const refused = () => log.find((l) => /empowernav (message|link notice): /.test(l) && notice.test(l));
  while (!refused() && Date.now() < deadline) await new Promise((r) => setTimeout(r, 200));
  const said = log.filter((l) => /empowernav (message|link notice)/.test(l));
  if (!refused()) failures.push(`${file} answered ${answer.status} gave no notice naming it (log: ${JSON.stringify(said)})`);
  // A few more frames: the download is not waited for again.
  await new Promise((r) => setTimeout(r, 3000));
  const waits = log.filter((l) => /empowernav message: downloading/.test(l)).length;
  if (waits > 1) failures.push(`${file} answered ${answer.status} was waited for ${waits} times`);
  if (log.some((l) => /empowernav compare: /.test(l))) failures.push(`compare mode opened without ${file}`);
  await context.close();
  return refused() ?? null;
}
result.missingModel = await withBrokenModel('sac/actor.bpk', { status: 404, body: 'not here' }, 'orca,sac',
  /sac is unavailable: .*models\/sac\/actor\.bpk.*HTTP 404/);
result.damagedModel = await withBrokenModel('sarl/model.bpk', { status: 200, body: Buffer.alloc(4096, 7) }, 'orca,sarl',
  /sarl is unavailable: .*model\.bpk: damaged/);
partDone('4b');
// 5. A lesson link: lesson 5 opens compare mode with its 3 panes (ORCA, SARL, no robot); a hostile
//    query (unknown keys, a huge and a unicode value) is ignored without a console error.
{
  const sep = url.includes('?') ? '&' : '?';
  const junk = `junk=${'x'.repeat(10000)}&seed=%E2%98%83&compare=NaN`;
  const { context, state } = await open({ viewport: { width: 1024, height: 768 } }, { url: `${url}${sep}${junk}&lesson=5` });
  await waitFor(state, () => state.frames >= 10 && state.compareStep >= 2, 'lesson 5 did not open compare mode');
  if (state.comparePanes !== 3) failures.push(`lesson 5 shows ${state.comparePanes} panes, not 3`);
  // Each ignored value is named in a notice (the panel shows the same lines).
  const notices = state.log.filter((l) => /empowernav link notice/.test(l));
  for (const needle of ['ignored junk: 10000 characters long (at most 64)', 'ignored seed="\u2603"', 'ignored compare="NaN"']) {
    if (!notices.some((n) => n.includes(needle))) failures.push(`no notice "${needle}" among ${JSON.stringify(notices)}`);
  }
  result.lesson = { panes: state.comparePanes, step: state.compareStep, notices: notices.length };
  await context.close();
}
partDone('5');
// 6. A link with state opens that state, paused at its step, and the page's address is rewritten
//    to the view's link (history.replaceState); key G downloads the episode as a GIF.
{
  const sep = url.includes('?') ? '&' : '?';
  const query = '?policy=linear&humans=8&scenario=circle&visible=1&case=7&speed=2&step=12';
  const { context, page, state } = await open({ viewport: { width: 1280, height: 800 }, acceptDownloads: true }, { url: `${url}${sep}${query.slice(1)}` });
  await waitFor(state, () => state.frames >= 10, 'the linked view did not open');
  const opened = state.log.map((l) => l.match(/empowernav link opened (\?\S*)/)).find(Boolean);
  if (!opened || opened[1] !== query) failures.push(`the link opened ${opened && opened[1]}, not ${query}`);
  const address = await page.evaluate(() => location.search);
  if (address !== query) failures.push(`the page's address shows ${address}, not ${query}`);
  if (state.step !== 12) failures.push(`the linked view is at step ${state.step}, not 12 (paused there)`);
  await page.mouse.click(1250, 60);
  const download = page.waitForEvent('download', { timeout: timeoutMs });
  await page.keyboard.press('g');
  const gif = await download;
  const bytes = fs.readFileSync(await gif.path());
  const header = bytes.subarray(0, 6).toString('latin1');
  await waitFor(state, () => state.log.some((l) => /empowernav downloaded/.test(l)), 'no download was reported');
  const said = state.log.find((l) => /empowernav downloaded/.test(l)) || '';
  if (header !== 'GIF89a') failures.push(`the download is not a GIF (${header})`);
  if (!/13 frames/.test(said)) failures.push(`the GIF should hold steps 0..12 (13 frames): ${said}`);
  result.link = { query, address, step: state.step, gif: { name: gif.suggestedFilename(), bytes: bytes.length, said } };
  await context.close();
}
partDone('6');
// 7. An ONNX policy through the page: picked, then a damaged file and the example dropped.
{
  const example = new URL('../../assets/models/onnx/straight-up.onnx', import.meta.url);
  const bytes = [...fs.readFileSync(example)];
  expectedWarnings.push(/ONNX policy refused: cut\.onnx/);
  const { context, page, state } = await open({ viewport: { width: 1280, height: 800 } });
  await waitFor(state, () => state.frames >= 5, 'the page did not start');
  const loaded = () => state.log.filter((l) => /empowernav loaded onnx:straight-up and chose it/.test(l)).length;
  await page.setInputFiles('#empowernav-onnx-file', example.pathname);
  await waitFor(state, () => loaded() === 1, 'the picked ONNX file did not load');
  // The app reports its step every 60 frames or 2 s, and an episode of this robot ends within about
  // 20 steps, so "5 steps more" may never be reported: any later report with another step shows
  // the simulation going on under the loaded policy.
  const [stepAtLoad, framesAtLoad] = [state.step, state.frames];
  await waitFor(state, () => state.frames > framesAtLoad && state.step !== stepAtLoad, 'the ONNX robot did not step');
  const address = await page.evaluate(() => location.search);
  if (!address.includes('policy=onnx%3Astraight-up')) failures.push(`the address does not name the ONNX policy: ${address}`);
  const drop = (name, data) => page.evaluate(([name, data]) => {
    const transfer = new DataTransfer();
    transfer.items.add(new File([new Uint8Array(data)], name));
    document.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
  }, [name, data]);
  await drop('cut.onnx', bytes.slice(0, 40));
  await waitFor(state, () => state.log.some((l) => /ONNX policy refused: cut\.onnx: /.test(l)), 'a damaged file was not refused');
  await drop('straight-up.onnx', bytes);
  await waitFor(state, () => loaded() === 2, 'the dropped ONNX file did not load');
  result.onnx = { loaded: loaded(), step: state.step, address, refused: state.log.find((l) => /ONNX policy refused/.test(l)) };
  await context.close();
}
partDone('7');
// 8. The measure shown, from the link: lesson 1 on reach and on map_exact, paused at step 6.
{
  const sep = url.includes('?') ? '&' : '?';
  const count = (png, c, tolerance) => {
    let n = 0;
    for (let i = 0; i < png.data.length; i += 4) {
      const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
      if (Math.abs(r - c[0]) <= tolerance && Math.abs(g - c[1]) <= tolerance && Math.abs(b - c[2]) <= tolerance) n++;
    }
    return n;
  };
  const seen = {};
  for (const measure of ['reach', 'map_exact']) {
    const query = `lesson=1&measure=${measure}&step=6`;
    const { context, page, state } = await open({ viewport: { width: 1280, height: 800 } }, { url: `${url}${sep}${query}` });
    await waitFor(state, () => state.frames >= 10 && state.step >= 6, `the link ?${query} did not open at step 6`);
    const file = path.join(docs, `screenshot-browser-measure-${measure}.png`);
    await page.screenshot({ path: file });
    const png = PNG.sync.read(fs.readFileSync(file));
    // The scale's top (yellow) and bottom (dark purple); the teaching view's free actions (green).
    seen[measure] = { yellow: count(png, [253, 231, 37], 30), purple: count(png, [68, 1, 84], 30), green: count(png, [40, 160, 70], 20) };
    if (seen[measure].green < 300) failures.push(`?${query}: the watched human's 33 ways are not drawn (${seen[measure].green} green pixels)`);
    await context.close();
  }
  if (!(seen.reach.yellow > seen.map_exact.yellow + 150)) failures.push(`reach should colour the lone walker yellow, map_exact not: ${JSON.stringify(seen)}`);
  result.measure = seen;
}
partDone('8');
// 9. A scenario with walls from the link: the doorway's two wall segments are drawn.
{
  const sep = url.includes('?') ? '&' : '?';
  const query = 'scenario=doorway&policy=orca&visible=1&case=2&step=4';
  const { context, page, state } = await open({ viewport: { width: 1280, height: 800 } }, { url: `${url}${sep}${query}` });
  await waitFor(state, () => state.frames >= 10 && state.step >= 4, `the link ?${query} did not open at step 4`);
  const file = path.join(docs, 'screenshot-browser-doorway.png');
  await page.screenshot({ path: file });
  const png = PNG.sync.read(fs.readFileSync(file));
  // The walls' colour (palette::WALL_RGB8).
  let wall = 0;
  for (let i = 0; i < png.data.length; i += 4) {
    const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
    if (Math.abs(r - 64) <= 6 && Math.abs(g - 64) <= 6 && Math.abs(b - 70) <= 6) wall++;
  }
  if (wall < 800) failures.push(`?${query}: the doorway's walls are not drawn (${wall} wall pixels)`);
  result.doorway = { wall };
  await context.close();
}
partDone('9');
await browser.close();

result.problems = problems;
console.log(JSON.stringify(result));
if (problems.length) failures.push(`console problems:\n  ${problems.join('\n  ')}`);
if (failures.length) { console.error(failures.join('\n')); process.exit(1); }
