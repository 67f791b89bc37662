#!/usr/bin/env node
// Validates glTF/GLB files with the official Khronos glTF validator (npm `gltf-validator`) and
// prints one JSON report per file, as a JSON array on stdout:
//   [{"file", "numErrors", "numWarnings", "numInfos", "numHints", "messages": [{code, severity, pointer, message}]}]
// severity: 0 error, 1 warning, 2 info, 3 hint. Exit code 0 when every file was validated (the
// caller judges the reports), 2 when the validator is missing or a file cannot be read.
// Usage: node validate.js FILE...   (run `npm ci` in this folder first)
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed: run `npm ci` in ' + __dirname +
    ' (or .ci/install-deps.sh)');
  process.exit(2);
}

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // no limit
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      const p = path.resolve(path.dirname(file), decodeURIComponent(uri));
      fs.readFile(p, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
    }),
  });
  const issues = report.issues;
  return {
    file,
    validatorVersion: report.validatorVersion,
    numErrors: issues.numErrors,
    numWarnings: issues.numWarnings,
    numInfos: issues.numInfos,
    numHints: issues.numHints,
    messages: issues.messages.map((m) => ({
      code: m.code, severity: m.severity, pointer: m.pointer || null, message: m.message,
    })),
  };
}

(async () => {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error('usage: node validate.js FILE...');
    process.exit(2);
  }
  const reports = [];
  for (const f of files) {
    try {
      reports.push(await validate(f));
    } catch (e) {
      console.error(f + ': ' + e);
      process.exit(2);
    }
  }
  process.stdout.write(JSON.stringify(reports, null, 1) + '\n');
})();
