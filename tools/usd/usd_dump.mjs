// Parses a .usda with TinyUSDZ (npm, WebAssembly; it runs only in a browser, so in Debian's
// headless Chromium) and writes what it read as JSON: the stage metadata, every BasisCurves prim
// (type, basis, wrap, curveVertexCounts, widths, fiber ids and points at every time sample) and
// every mesh (points, triangles). The curves are taken from TinyUSDZ's own printout of the layer,
// so every number is one TinyUSDZ parsed and typed. Exits 1 when TinyUSDZ refuses the file.
//   npm ci --prefix tools/usd && node tools/usd/usd_dump.mjs FILE.usda OUT.json
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const here = path.dirname(new URL(import.meta.url).pathname);
const [usdFile, outFile] = process.argv.slice(2);
if (!usdFile || !outFile) {
  console.error('usage: node usd_dump.mjs FILE.usda OUT.json');
  process.exit(2);
}
const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm' };
const server = http.createServer((req, res) => {
  const url = req.url.split('?')[0];
  const file = url === '/stage.usda' ? usdFile
    : url.startsWith('/tinyusdz/') ? path.join(here, 'node_modules', url.slice(1))
    : url === '/' || url === '/index.html' ? path.join(here, 'index.html') : null;
  if (!file) { res.writeHead(404); res.end(); return; }
  fs.readFile(file, (err, data) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
    res.end(data);
  });
}).listen(0, '127.0.0.1');
await new Promise((r) => server.once('listening', r));
const context = await chromium.launchPersistentContext(
  fs.mkdtempSync(path.join(os.tmpdir(), 'chromium-')), {
    executablePath: '/usr/bin/chromium', headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--no-first-run'] });
let parsed;
try {
  const page = await context.newPage();
  page.on('pageerror', (e) => console.error('page error:', e.message));
  await page.goto(`http://127.0.0.1:${server.address().port}/index.html`);
  await page.waitForFunction(() => window.ready === true, null, { timeout: 60000 });
  parsed = await page.evaluate(() => window.parseUsd('/stage.usda'));
} finally {
  await context.close();
  server.close();
}
if (parsed.error) {
  console.error(`${usdFile}: TinyUSDZ refused it: ${parsed.error}`);
  process.exit(1);
}

const numbers = (text) => (text.match(/[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?/g) ?? []).map(Number);
const metadata = {};
const curves = [];
let prim = null, samples = null;
for (const line of parsed.layer.split('\n')) {
  const t = line.trim();
  let m;
  if (samples) {  // inside points.timeSamples = { ... }
    if (t === '}') { samples = null; continue; }
    if ((m = t.match(/^([-+\d.eE]+):\s*\[(.*)\],?$/))) samples[m[1]] = numbers(m[2]);
    continue;
  }
  if ((m = t.match(/^def BasisCurves "(.+)"/))) {
    prim = { name: m[1], samples: {} };
    curves.push(prim);
  } else if ((m = t.match(/^def \w+ "/))) {
    prim = null;
  } else if (!prim && (m = t.match(/^(upAxis|metersPerUnit|timeCodesPerSecond|framesPerSecond|startTimeCode|endTimeCode|defaultPrim) = "?([^"]*)"?$/))) {
    metadata[m[1]] = Number.isNaN(Number(m[2])) ? m[2] : Number(m[2]);
  } else if (prim && (m = t.match(/^uniform token (type|basis|wrap) = "(\w+)"/))) {
    prim[m[1]] = m[2];
  } else if (prim && (m = t.match(/^int\[\] curveVertexCounts = \[(.*)\]/))) {
    prim.counts = numbers(m[1]);
  } else if (prim && (m = t.match(/^float\[\] widths = \[(.*)\]/))) {
    prim.widths = numbers(m[1]);
  } else if (prim && (m = t.match(/^int\[\] primvars:fiberId = \[(.*)\]/))) {
    prim.fiberIds = numbers(m[1]);
  } else if (prim && (m = t.match(/^color3f\[\] primvars:displayColor = \[(.*)\]/))) {
    prim.colours = numbers(m[1]).length / 3;
  } else if (prim && t.startsWith('point3f[] points.timeSamples = {')) {
    samples = prim.samples;
  }
}
fs.writeFileSync(outFile, JSON.stringify({ metadata, curves, meshes: parsed.meshes }));
console.log(`${usdFile}: TinyUSDZ read ${curves.length} BasisCurves prims, ` +
            `${curves.reduce((n, c) => n + (c.counts?.length ?? 0), 0)} curves, ` +
            `${parsed.meshes.length} meshes`);
