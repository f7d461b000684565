// Serves index.html and a .glb on 127.0.0.1, loads them in headless Chromium (three.js, WebGL2 via
// SwiftShader), plays the animation, and writes screenshots at the start and the middle. Exits 1
// if the model does not load, nothing moves, the page logs an error, or, with --upright (a scene
// with a floor), the default +Y-up camera does not see water above and the floor below. Prints
// the load, first-frame and animation-evaluation times. With --same-as PLAIN.glb (FILE.glb being
// the same export compressed with meshopt), also exits 1 unless three.js decodes FILE.glb to
// PLAIN.glb's vertices and triangles, its keys and bones within 1e-4. --camera EX,EY,EZ,TX,TY,TZ,FOV
// places the camera (glTF's +Y-up coordinates); with --spotted-column, the check also exits 1
// unless the middle third of the first frame is mostly red with some green (a close-up of the
// strawberry anemone's spotted column).
//   npm ci --prefix tools/gltf/three && node tools/gltf/three/three_check.mjs FILE.glb OUTDIR [--upright] [--fast-bind] [--same-as PLAIN.glb] [--camera ...] [--spotted-column]
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const here = path.dirname(new URL(import.meta.url).pathname);
const [glb, outDir, ...flags] = process.argv.slice(2);
const upright = flags.includes('--upright');
const fastBind = flags.includes('--fast-bind');  // index.html?fastBind: a map for the node lookup
const reference = flags.includes('--same-as') ? flags[flags.indexOf('--same-as') + 1] : null;
const placedCamera = flags.includes('--camera') ? flags[flags.indexOf('--camera') + 1] : null;
const spottedColumn = flags.includes('--spotted-column');
const errors = [];
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary' };
const server = http.createServer((req, res) => {
  const url = req.url.split('?')[0];
  if (url === '/favicon.ico') { res.writeHead(204); res.end(); return; }  // not an error
  const file = url === '/model.glb' ? glb
             : url === '/reference.glb' && reference ? reference
             : path.join(here, url === '/' ? 'index.html' : url);
  fs.readFile(file, (err, data) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
    res.end(data);
  });
}).listen(0, '127.0.0.1');
await new Promise((r) => server.once('listening', r));
const port = server.address().port;
const context = await chromium.launchPersistentContext(fs.mkdtempSync(path.join(os.tmpdir(), 'chromium-')), {
  executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 640, height: 480 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'] });
const page = await context.newPage();
page.on('pageerror', (e) => { console.log('page error:', e.message); errors.push(e.message); });
page.on('console', (m) => { if (m.type() === 'error') { console.log('console error:', m.text()); errors.push(m.text()); } });
const query = new URLSearchParams();
if (fastBind) query.set('fastBind', '');
if (placedCamera) query.set('camera', placedCamera);
await page.goto(`http://127.0.0.1:${port}/index.html?${query}`);
await page.waitForFunction(() => window.report !== undefined, null, { timeout: 60000 });
const report = await page.evaluate(() => window.report);
console.log('three.js:', JSON.stringify(report));
fs.mkdirSync(outDir, { recursive: true });
const shots = [];
for (const t of [0, report.duration / 2]) {
  const data = await page.evaluate((time) => window.shotAt(time), t);
  const bytes = Buffer.from(data.split(',')[1], 'base64');
  fs.writeFileSync(path.join(outDir, `three-${t.toFixed(2)}s.png`), bytes);
  shots.push(bytes);
}
const halves = await page.evaluate(() => window.halvesAt(0));
const colours = spottedColumn ? await page.evaluate(() => window.reddishAndGreenishAt(0)) : null;
if (colours) console.log(`middle third: ${(100 * colours.red).toFixed(1)} % red, ${(100 * colours.green).toFixed(1)} % green`);
const spotted = !colours || (colours.red > 0.3 && colours.green > 0.01);
const comparison = reference ? await page.evaluate(() => window.compareWithReference(1e-4)) : null;
if (comparison) console.log('against the plain export:', JSON.stringify(comparison));
await context.close();
server.close();
const moved = !shots[0].equals(shots[1]);
console.log(`frames at 0 s and ${(report.duration / 2).toFixed(2)} s differ: ${moved}`);
// Water: the top quarter within a few levels of the background; the floor: the bottom quarter
// far from it.
const distance = (c) => Math.hypot(...c.map((v, i) => v - report.background[i]));
const isUpright = distance(halves.top) < 12 && distance(halves.bottom) > 40;
console.log(`top quarter ${halves.top.map(Math.round)}, bottom quarter ${halves.bottom.map(Math.round)}` +
            ` (water ${report.background}): upright ${isUpright}`);
console.log(`load ${report.loadMs.toFixed(0)} ms, then binding the tracks ${report.bindMs.toFixed(0)} ms ` +
            `and the first draw ${report.drawMs.toFixed(0)} ms: first frame ${report.firstFrameMs.toFixed(0)} ms, ` +
            `evaluate ${report.evaluateMs.toFixed(1)} ms per frame, ${report.tracks} tracks`);
const ok = report.skinned > 0 && report.duration > 0 && moved && errors.length === 0 &&
           (!upright || isUpright) && (!comparison || comparison.ok) && spotted;
process.exit(ok ? 0 : 1);
