#!/usr/bin/env node
// Runs the Khronos glTF validator (npm `gltf-validator`, pinned in tests/js/package.json) on
// one .glb/.gltf file. Prints one JSON line with the report summary on stdout, every error
// (and the first warnings) on stderr, and exits 1 when the report has any error, 2 on usage
// or load problems. Degenerate triangles are promoted to errors: a printable mesh has none.
//
//   NODE_PATH=target/node/node_modules node tests/js/validate_gltf.js FILE.glb
"use strict";
const fs = require("fs");
const path = require("path");

function fail(code, msg) {
  process.stderr.write(`validate_gltf: ${msg}\n`);
  process.exit(code);
}

const file = process.argv[2];
if (!file || process.argv.length > 3) fail(2, "usage: validate_gltf.js FILE.glb");

let validator;
try {
  validator = require("gltf-validator");
} catch (e) {
  fail(2, `cannot load gltf-validator (${e.message}); run scripts/setup-test-env.sh and set NODE_PATH=target/node/node_modules`);
}

let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  fail(2, `cannot read ${file}: ${e.message}`);
}

validator
  .validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // unlimited
    severityOverrides: { ACCESSOR_INDEX_TRIANGLE_DEGENERATE: 0 },
    externalResourceFunction: (uri) =>
      Promise.reject(`external resource ${uri} not allowed: a .glb must be self-contained`),
  })
  .then((report) => {
    const issues = report.issues;
    const summary = {
      file,
      validator: `${report.validatorVersion}`,
      mimeType: report.mimeType,
      numErrors: issues.numErrors,
      numWarnings: issues.numWarnings,
      numInfos: issues.numInfos,
      numHints: issues.numHints,
      truncated: issues.truncated,
      drawCallCount: report.info ? report.info.drawCallCount : null,
      totalVertexCount: report.info ? report.info.totalVertexCount : null,
      totalTriangleCount: report.info ? report.info.totalTriangleCount : null,
    };
    const sev = ["error", "warning", "info", "hint"];
    let shownWarnings = 0;
    for (const m of issues.messages) {
      if (m.severity === 0 || (m.severity === 1 && shownWarnings++ < 20)) {
        process.stderr.write(
          `validate_gltf: ${sev[m.severity]} ${m.code} at ${m.pointer || m.offset || "-"}: ${m.message}\n`
        );
      }
    }
    process.stdout.write(JSON.stringify(summary) + "\n");
    if (issues.numErrors > 0) {
      fail(1, `${file}: ${issues.numErrors} error(s) reported by gltf-validator ${report.validatorVersion}`);
    }
  })
  .catch((e) => fail(2, `validator crashed on ${file}: ${e}`));
