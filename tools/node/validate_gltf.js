// Validates a .glb/.gltf with the Khronos glTF validator and prints its
// report summary; exits 1 when the report has errors, 2 on a usage or read
// failure. Used by somkb's mesh export test and by hand:
//   node tools/node/validate_gltf.js FILE.glb
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate_gltf.js FILE.glb');
  process.exit(2);
}
let data;
try {
  data = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error(`${file}: cannot read (${e.message})`);
  process.exit(2);
}
validator
  .validateBytes(data, {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)), (err, buf) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(buf)));
      }),
  })
  .then((report) => {
    const i = report.issues;
    console.log(`errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
    for (const m of i.messages.filter((x) => x.severity === 0).slice(0, 20))
      console.log(`error ${m.code} at ${m.pointer || ''}: ${m.message}`);
    process.exit(i.numErrors > 0 ? 1 : 0);
  })
  .catch((e) => {
    console.error(`${file}: validator failed (${e})`);
    process.exit(2);
  });
