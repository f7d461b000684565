// Validates a .glb with the Khronos glTF validator. Prints one summary line and the validator's
// info as JSON; exits 1 on any error or warning.
import fs from 'node:fs';
import validator from 'gltf-validator';

const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
const report = await validator.validateBytes(bytes, {
  uri: file, maxIssues: 100, writeTimestamp: false,
  externalResourceFunction: (uri) => Promise.reject(new Error('no external resources: ' + uri)),
});
const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
console.log(`validator ${report.validatorVersion}: errors=${numErrors} warnings=${numWarnings} infos=${numInfos} hints=${numHints}`);
for (const m of messages.slice(0, 20)) {
  console.log(`  [${['ERROR', 'WARNING', 'INFO', 'HINT'][m.severity]}] ${m.code} ${m.pointer ?? ''} ${m.message}`);
}
const animations = report.info.animationCount;
console.log('info: ' + JSON.stringify(report.info));
process.exit(numErrors || numWarnings || !animations ? 1 : 0);
