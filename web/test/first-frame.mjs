// The first frame of each served build, timed alternately in one run: headless Chromium (software
// WebGL), the network throttled to 20 Mbit/s with 20 ms latency, a fresh browser context each load
// (no cache). Prints each load and the median per build.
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
async function firstFrame(url) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  let at = null;
  page.on('console', (m) => { if (at === null && /empowernav first frame/.test(m.text())) at = Date.now(); });
  const cdp = await context.newCDPSession(page);
  await cdp.send('Network.enable');
  await cdp.send('Network.emulateNetworkConditions', { offline: false, latency: 20, downloadThroughput: mbit * 1e6 / 8, uploadThroughput: 5e6 / 8 });
  const start = Date.now();
  await page.goto(url);
  while (at === null && Date.now() - start < 120000) await new Promise((r) => setTimeout(r, 50));
  await context.close();
  if (at === null) throw new Error(`${url}: no first frame within 120 s`);
  return (at - start) / 1000;
}
for (let r = 0; r < Number(rounds); r++) {
  // Alternate which build goes first, so neither always meets a warmer machine.
  for (const b of r % 2 ? [...builds].reverse() : builds) {
    const s = await firstFrame(b.url);
    b.seconds.push(s);
    console.log(`round ${r + 1}: ${b.label} first frame ${s.toFixed(3)} s`);
  }
}
await browser.close();
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };
for (const b of builds) console.log(`${b.label}: median first frame ${median(b.seconds).toFixed(3)} s (${b.seconds.length} loads, ${mbit} Mbit/s)`);
