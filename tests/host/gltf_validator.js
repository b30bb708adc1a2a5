// Runs the Khronos glTF validator (npm gltf-validator) on one .glb and prints its report as JSON.
// usage: node gltf_validator.js NODE_MODULES_DIR FILE.glb
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require(path.resolve(process.argv[2], 'gltf-validator'));
const file = process.argv[3];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {uri: path.basename(file), maxIssues: 0})
    .then((report) => {
      process.stdout.write(JSON.stringify(report));
    })
    .catch((error) => {
      process.stderr.write('validator failed: ' + error + '\n');
      process.exit(1);
    });
