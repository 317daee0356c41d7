// Runs the Khronos glTF validator (npm gltf-validator, in web/node_modules) over .glb files:
// one line per file with its error, warning, info and hint counts, then every error and warning.
//   node tests/cli/gltf-validate.js FILE.glb...
// Exits 0 when no file has an error or a warning, 1 otherwise, 2 when a file cannot be read.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require(path.resolve(__dirname, '../../web/node_modules/gltf-validator'));

async function main(files) {
  if (files.length === 0) {
    console.error('gltf-validate.js: error: no files given');
    return 2;
  }
  let bad = 0;
  for (const f of files) {
    let bytes;
    try {
      bytes = new Uint8Array(fs.readFileSync(f));
    } catch (e) {
      console.error(`gltf-validate.js: error: cannot read (${f})`);
      return 2;
    }
    const report = await validator.validateBytes(bytes, { uri: path.basename(f), maxIssues: 50 });
    const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
    console.log(`${f}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`);
    for (const m of messages)
      if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer || '-'}: ${m.message}`);
    if (numErrors || numWarnings) bad += 1;
  }
  return bad ? 1 : 0;
}

main(process.argv.slice(2)).then((code) => process.exit(code), (e) => {
  console.error(`gltf-validate.js: error: ${e && e.message ? e.message : e}`);
  process.exit(2);
});
