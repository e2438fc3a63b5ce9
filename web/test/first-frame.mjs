// The first frame of each served build, timed alternately in one run: headless Chromium (software
// WebGL), the network throttled to 20 Mbit/s with 20 ms latency, a fresh browser context each load
// (no cache). Prints each load (with where its time went) and the median per build.
// Usage: node first-frame.mjs ROUNDS LABEL=URL [LABEL=URL ...]   (env THROTTLE_MBIT, default 20)
import { chromium } from 'playwright-core';

const [rounds, ...sides] = process.argv.slice(2);
const builds = sides.map((s) => { const i = s.indexOf('='); return { label: s.slice(0, i), url: s.slice(i + 1), seconds: [] }; });
if (!(Number(rounds) >= 1) || builds.length === 0 || builds.some((b) => !b.label || !b.url)) {
  console.error('usage: node first-frame.mjs ROUNDS LABEL=URL [LABEL=URL ...] (ROUNDS >= 1)');
  process.exit(2);
}
const mbit = Number(process.env.THROTTLE_MBIT ?? 20);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist',
    '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
// Where a load's time goes, in ms since navigation began: the module downloaded (resource
// timing), compiled (compileStreaming resolved: it compiles while it downloads), instantiated,
// and the app's first frame (the console call's own timestamp).
async function timeline(page, cdp) {
  let first = null;
  cdp.on('Runtime.consoleAPICalled', (e) => {
    if (first === null && e.args.some((a) => /empowernav first frame/.test(String(a.value)))) first = e.timestamp;
  });
  await cdp.send('Runtime.enable');
  await page.addInitScript(() => {
    const marks = (globalThis.__empowernavLoad = {});
    const compile = WebAssembly.compileStreaming;
    WebAssembly.compileStreaming = async (...a) => { const m = await compile(...a); marks.compiled = performance.now(); return m; };
    const instantiate = WebAssembly.instantiate;
    WebAssembly.instantiate = async (...a) => { const r = await instantiate(...a); marks.instantiated = performance.now(); return r; };
  });
  return async () => {
    const t = await page.evaluate(() => ({
      origin: performance.timeOrigin,
      module: performance.getEntriesByType('resource').find((e) => e.name.endsWith('.wasm'))?.responseEnd,
      ...globalThis.__empowernavLoad,
    }));
    const ms = (x) => (x === undefined || x === null ? '?' : `${Math.round(x)}`);
    return `module downloaded ${ms(t.module)} ms, compiled ${ms(t.compiled)}, instantiated ${ms(t.instantiated)}, first frame ${ms(first === null ? null : first - t.origin)}`;
  };
}

async function firstFrame(url) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  let at = null;
  page.on('console', (m) => { if (at === null && /empowernav first frame/.test(m.text())) at = Date.now(); });
  const cdp = await context.newCDPSession(page);
  const where = await timeline(page, cdp);
  await cdp.send('Network.enable');
  await cdp.send('Network.emulateNetworkConditions', { offline: false, latency: 20, downloadThroughput: mbit * 1e6 / 8, uploadThroughput: 5e6 / 8 });
  const start = Date.now();
  await page.goto(url);
  while (at === null && Date.now() - start < 120000) await new Promise((r) => setTimeout(r, 50));
  const spent = at === null ? '' : await where();
  await context.close();
  if (at === null) throw new Error(`${url}: no first frame within 120 s`);
  return { seconds: (at - start) / 1000, spent };
}
for (let r = 0; r < Number(rounds); r++) {
  // Alternate which build goes first, so neither always meets a warmer machine.
  for (const b of r % 2 ? [...builds].reverse() : builds) {
    const { seconds, spent } = await firstFrame(b.url);
    b.seconds.push(seconds);
    console.log(`round ${r + 1}: ${b.label} first frame ${seconds.toFixed(3)} s (${spent})`);
  }
}
await browser.close();
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };
for (const b of builds) console.log(`${b.label}: median first frame ${median(b.seconds).toFixed(3)} s (${b.seconds.length} loads, ${mbit} Mbit/s)`);
