// Validates GLB files with the Khronos glTF validator (npm gltf-validator).
// Usage: node scripts/validate_glb.mjs FILE.glb [FILE.glb ...]
// Prints one summary line per file (errors, warnings, infos, hints) and
// every error and warning message; exits 1 if any file has an error OR a
// warning, 2 on a usage or read error.
import validator from 'gltf-validator';
import { readFile } from 'node:fs/promises';
import { fileArgs } from './file_args.mjs';
import path from 'node:path';

const files = fileArgs('node validate_glb.mjs FILE.glb [FILE.glb ...]');
let bad = 0;
for (const file of files) {
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (e) {
    console.error(`${file}: cannot read: ${e.message}`);
    process.exit(2);
  }
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    // Unused objects and similar notes are infos/hints: reported, not fatal.
  });
  const i = report.issues;
  console.log(
    `${file}: validator ${report.validatorVersion}: ${i.numErrors} errors, ${i.numWarnings} warnings, ` +
      `${i.numInfos} infos, ${i.numHints} hints`
  );
  for (const m of i.messages) {
    if (m.severity <= 1) {
      const sev = m.severity === 0 ? 'error' : 'warning';
      console.log(`  ${sev} ${m.code} at ${m.pointer ?? m.offset ?? '?'}: ${m.message}`);
    }
  }
  if (i.numErrors > 0 || i.numWarnings > 0) bad += 1;
}
process.exit(bad > 0 ? 1 : 0);
