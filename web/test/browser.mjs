// Loads the served visualiser in headless Chromium (software WebGL), waits until the app has
// stepped, screenshots the page, and checks: the canvas is not blank, agents are drawn, and no
// console error or panic was logged. Usage: node browser.mjs URL SCREENSHOT.png
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import fs from 'node:fs';

const [url, out = 'browser.png'] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist',
    '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
    '--disable-sync'],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const errors = [];
let frames = 0, step = 0, frameMs = null, simulationMs = null;
page.on('console', (m) => {
  const text = m.text();
  if (m.type() === 'error' || /panicked/.test(text)) errors.push(text);
  const f = text.match(/empowernav frame (\d+) \(mean frame ([\d.]+) ms, of it simulation \+ scoring ([\d.]+) ms\), simulation step (\d+)/);
  if (f) { frames = +f[1]; frameMs = +f[2]; simulationMs = +f[3]; step = +f[4]; }
});
page.on('pageerror', (e) => errors.push(String(e)));
await page.goto(url);
const deadline = Date.now() + (+process.env.BROWSER_TIMEOUT_MS || 300000);
while ((frames < 120 || step < 1) && errors.length === 0 && Date.now() < deadline) {
  await page.waitForTimeout(1000);
}
await page.screenshot({ path: out });
await browser.close();

const png = PNG.sync.read(fs.readFileSync(out));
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
const result = { frames, step, frameMs, simulationMs, colours: colours.size, robot, coloured, errors };
console.log(JSON.stringify(result));
const failures = [];
if (frames < 120 || step < 1) failures.push(`the app did not report 120 frames and a step (frames ${frames}, step ${step})`);
if (colours.size < 50) failures.push('the page looks blank');
if (robot < 50) failures.push('no robot drawn');
if (coloured < 500) failures.push('no agents drawn');
if (errors.length) failures.push(`console errors: ${errors.join(' | ')}`);
if (failures.length) { console.error(failures.join('\n')); process.exit(1); }
