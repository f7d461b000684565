// What both web tests compare with: node positions from the native command line.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

// Runs `anemone simulate` for `steps` steps in the scene's precision and returns the largest
// difference of `positions` (x, y, z per node, fiber after fiber from `offsets`) from its last
// step, with the scene's size (the largest coordinate) to scale it by.
export function differenceFromNative(cli, scene, steps, positions, offsets, workDir) {
  const csv = path.join(workDir, `${path.basename(scene)}-native.csv`);
  execFileSync(cli, ['simulate', scene, '--steps', String(steps), '--every', String(steps),
                     '-o', csv]);
  const rows = fs.readFileSync(csv, 'utf8').trim().split('\n').slice(1)
    .map((line) => line.split(',').map(Number)).filter((r) => r[0] === steps);
  if (rows.length * 3 !== positions.length)
    throw new Error(`${rows.length} nodes natively, ${positions.length / 3} here`);
  let size = 0, worst = 0;
  for (const r of rows) size = Math.max(size, Math.abs(r[4]), Math.abs(r[5]), Math.abs(r[6]));
  for (const [, , fiber, node, x, y, z] of rows) {
    const at = 3 * (offsets[fiber] + node);
    worst = Math.max(worst, Math.abs(positions[at] - x), Math.abs(positions[at + 1] - y),
                     Math.abs(positions[at + 2] - z));
  }
  return { nodes: rows.length, worst, size };
}
