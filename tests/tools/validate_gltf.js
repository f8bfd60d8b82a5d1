// Validates glTF files with the Khronos glTF-Validator (npm `gltf-validator`, found through
// NODE_PATH).  Usage: node validate_gltf.js FILE...  Exit 0 when every file has zero errors
// and zero warnings, 1 otherwise, 3 when the validator is not installed.  ALL=1 also lists
// infos and hints.
let v;
try { v = require('gltf-validator'); } catch (e) { console.error('SKIPPED: gltf-validator is not installed (npm install gltf-validator; set NODE_PATH)'); process.exit(3); }
const fs = require('fs'); const path = require('path');
let bad = 0;
(async () => {
for (const f of process.argv.slice(2)) {
  const data = new Uint8Array(fs.readFileSync(f));
  const r = await v.validateBytes(data, {uri: path.basename(f), maxIssues: 50, externalResourceFunction: (u) => Promise.reject('external resource ' + u)});
  const i = r.issues;
  console.log(`${f}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
  for (const m of i.messages) if (m.severity <= (process.env.ALL ? 3 : 1)) console.log(`  ${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`);
  if (i.numErrors + i.numWarnings > 0) bad++;
}
process.exit(bad ? 1 : 0);
})();
