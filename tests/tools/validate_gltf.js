#!/usr/bin/env node
// Validates a .glb with the Khronos glTF validator (npm package "gltf-validator", found through
// NODE_PATH or a node_modules folder): prints the report's summary and every message, exits 0
// when there are no errors, 1 when there are, 2 when it cannot run.
'use strict';
const fs = require('fs');
const path = require('path');

if (process.argv.length < 3) {
  console.error('usage: validate_gltf.js FILE.glb');
  process.exit(2);
}
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed (npm install gltf-validator; set NODE_PATH)');
  process.exit(2);
}
const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 200,
  externalResourceFunction: (uri) => Promise.reject(new Error('external resource: ' + uri)),
}).then((report) => {
  const issues = report.issues;
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints`);
  for (const m of issues.messages) {
    const severity = ['error', 'warning', 'info', 'hint'][m.severity] || m.severity;
    console.log(`  ${severity} ${m.code} ${m.pointer || ''}: ${m.message}`);
  }
  process.exit(issues.numErrors > 0 ? 1 : 0);
}, (error) => {
  console.error(`${file}: validation failed: ${error}`);
  process.exit(1);
});
