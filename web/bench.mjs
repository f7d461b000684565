// The WebAssembly solver's speed under node against the native solver on one thread built for the
// baseline x86-64 instruction set, side by side in one run (docs/web.md#speed). A second module
// (say one built with -DANEMONE_WASM_SIMD=OFF) is measured in the same run when given.
// Usage: node --no-experimental-fetch web/bench.mjs BUILD_WEB_DIR ANEMONE_CLI [SCENE]
//          [REPETITIONS] [OTHER_BUILD_WEB_DIR]
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const [webDir, cli, sceneArg, repetitionsArg, otherDir] = process.argv.slice(2);
const sourceDir = path.resolve(path.dirname(new URL(import.meta.url).pathname), '..');
const scene = sceneArg ?? path.join(sourceDir, 'scenes', 'paper-performance.toml');
const repetitions = Number(repetitionsArg ?? 7);
const load = async (dir) => createRequire(import.meta.url)(path.resolve(dir, 'anemone.js'))();
const modules = [await load(webDir), ...(otherDir ? [await load(otherDir)] : [])];

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];

function wasmNodeStepsPerSecond(anemone, precision) {
  const { simulation: sim, diagnostics } =
    anemone.loadScene(fs.readFileSync(scene, 'utf8'), scene, { precision });
  if (!sim) throw new Error(diagnostics.map((d) => d.text).join('\n'));
  sim.step(5);  // warm-up: the first steps build the field's snapshots
  // As the native bench does: repetitions of about half a second each.
  const t0 = performance.now();
  sim.step(5);
  const stepsPerRepetition = Math.max(1, Math.round(5 * 500 / (performance.now() - t0)));
  const rates = [];
  for (let r = 0; r < repetitions; r++) {
    const start = performance.now();
    sim.step(stepsPerRepetition);
    rates.push(sim.nodeCount * stepsPerRepetition / ((performance.now() - start) / 1000));
  }
  const nodes = sim.nodeCount;
  sim.delete();
  return { rate: median(rates), nodes };
}

function nativeNodeStepsPerSecond(precision) {
  const out = execFileSync(cli, ['bench', scene, '--threads', '1', '--isa', 'baseline',
                                 '--precision', precision, '-r', String(repetitions)]).toString();
  const match = out.match(/^([0-9.]+e[+-][0-9]+) node-steps/);
  if (!match) throw new Error(`cannot read the native bench's output:\n${out}`);
  return Number(match[1]);
}

console.log(`scene ${path.basename(scene)}, ${repetitions} repetitions, median node-steps/s`);
console.log(`precision | WebAssembly (node)${otherDir ? ` | ${otherDir}` : ''} | ` +
            'native baseline x86-64, 1 thread | ratio');
for (const precision of ['single', 'double']) {
  const wasm = modules.map((m) => wasmNodeStepsPerSecond(m, precision));
  const native = nativeNodeStepsPerSecond(precision);
  console.log(`${precision} | ${wasm.map((w) => w.rate.toExponential(3)).join(' | ')} | ` +
              `${native.toExponential(3)} | ${wasm.map((w) => (w.rate / native).toFixed(2)).join(' | ')}` +
              `   (${wasm[0].nodes} nodes)`);
}
