// Runs the original TF.js graph model (pure-JavaScript TensorFlow.js: tfjs-core, tfjs-converter and the
// wasm backend, or the cpu backend) on the input blobs that usvt-detect --dump-tensors wrote, and compares its
// outputs with the converted ONNX model's outputs dumped beside them.
//
//   node tfjs_compare.js MODEL.json DUMP_DIR TOLERANCE NAME=TFJS_OUTPUT...
//
// Prints the largest absolute difference per output and photo; exits 0 when every one is within TOLERANCE,
// 1 when one is not, 2 on bad input (a missing file, a wrong size).
'use strict';
const fs = require('fs');
const path = require('path');
const tf = require('@tensorflow/tfjs-core');
require('@tensorflow/tfjs-converter');

function fail(message) {
  console.error(`tfjs_compare: ${message}`);
  process.exit(2);
}

function readF32(file, count) {
  if (!fs.existsSync(file)) fail(`${file}: missing`);
  const buf = fs.readFileSync(file);
  if (buf.length !== count * 4) fail(`${file}: ${buf.length} bytes, expected ${count * 4}`);
  return new Float32Array(buf.buffer, buf.byteOffset, count);
}

// A TF.js IOHandler over the files beside model.json (no fetch, no network).
function fileHandler(modelJson) {
  return {
    load: async () => {
      const model = JSON.parse(fs.readFileSync(modelJson, 'utf8'));
      const dir = path.dirname(modelJson);
      const specs = [];
      const parts = [];
      for (const group of model.weightsManifest) {
        specs.push(...group.weights);
        for (const p of group.paths) parts.push(fs.readFileSync(path.join(dir, p)));
      }
      const all = Buffer.concat(parts);
      const weightData = all.buffer.slice(all.byteOffset, all.byteOffset + all.length);
      return {modelTopology: model.modelTopology, weightSpecs: specs, weightData, format: model.format,
              generatedBy: model.generatedBy, convertedBy: model.convertedBy, signature: model.signature};
    },
  };
}

async function pickBackend() {
  try {
    require('@tensorflow/tfjs-backend-wasm');
    if (await tf.setBackend('wasm')) return 'wasm';
  } catch (e) {
    console.error(`tfjs_compare: wasm backend unavailable (${e.message}), trying cpu`);
  }
  require('@tensorflow/tfjs-backend-cpu');
  if (await tf.setBackend('cpu')) return 'cpu';
  fail('no TF.js backend (wasm or cpu) could be set');
}

async function main() {
  const [modelJson, dumpDir, tolText, ...pairs] = process.argv.slice(2);
  const tolerance = Number(tolText);
  if (!modelJson || !dumpDir || !(tolerance > 0) || pairs.length === 0) {
    fail('usage: tfjs_compare.js MODEL.json DUMP_DIR TOLERANCE NAME=TFJS_OUTPUT...');
  }
  const outputs = pairs.map((p) => {
    const [name, tfName] = p.split('=');
    if (!name || !tfName) fail(`'${p}' is not NAME=TFJS_OUTPUT`);
    return {name, tfName};
  });
  const backend = await pickBackend();
  const tfc = require('@tensorflow/tfjs-converter');
  const model = await tfc.loadGraphModel(fileHandler(modelJson));
  const shape = model.inputs[0].shape;
  const count = shape.reduce((a, b) => a * b, 1);
  const inputs = fs.readdirSync(dumpDir).filter((f) => f.endsWith('.input.f32')).sort();
  if (inputs.length === 0) fail(`${dumpDir}: no *.input.f32 files`);
  let worst = 0;
  for (const file of inputs) {
    const stem = file.slice(0, -'.input.f32'.length);
    const x = tf.tensor(readF32(path.join(dumpDir, file), count), shape);
    const start = Date.now();
    const ys = model.execute(x, outputs.map((o) => o.tfName));
    const ms = Date.now() - start;
    const line = [];
    for (let i = 0; i < outputs.length; ++i) {
      const y = await ys[i].data();
      const onnx = readF32(path.join(dumpDir, `${stem}.${outputs[i].name}.f32`), y.length);
      let diff = 0;
      for (let k = 0; k < y.length; ++k) diff = Math.max(diff, Math.abs(y[k] - onnx[k]));
      if (!(diff <= tolerance)) diff = Number.isNaN(diff) ? Infinity : diff;
      worst = Math.max(worst, diff);
      line.push(`${outputs[i].name} ${diff.toExponential(2)}`);
      ys[i].dispose();
    }
    x.dispose();
    console.log(`${stem}: max |tfjs - onnx| ${line.join(', ')} (${backend}, ${ms} ms)`);
  }
  console.log(`worst ${worst.toExponential(2)} over ${inputs.length} photos, tolerance ${tolerance}`);
  process.exit(worst <= tolerance ? 0 : 1);
}

main().catch((e) => fail(e.stack || String(e)));
