// ONNX Runtime (npm onnxruntime-node, CPU library shipped in the package) on the engine's network
// families, for the comparison in docs/benchmarks.md: one intra-op thread, sequential execution,
// full graph optimisation, batch 1. Times the native binding's synchronous run() call by call,
// prints the median and the minimum, each less the same statistic of the per-call overhead on a
// trivial model (x + 1 on one float).
//
// Setup (once, in the build tree):
//   npm install --ignore-scripts --prefix BUILD/ort onnxruntime-node
// Run:
//   NODE_PATH=BUILD/ort/node_modules node bench/engine_ort_bench.js BUILD/golden/engine

'use strict';
const path = require('path');
const ort = require('onnxruntime-node');
const { binding, initOrt } = require('onnxruntime-node/dist/binding');

const families = ['a_blind_mlp', 'b_history_mlp', 'c_depth_encoder', 'd_recurrent_head', 'e_history_actor'];

function seeded(size) {
  const data = new Float32Array(size);
  let state = 7;
  for (let i = 0; i < size; ++i) {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    data[i] = (state >>> 8) / (1 << 23) - 1;
  }
  return data;
}

async function open(file) {
  initOrt();
  const session = new binding.InferenceSession();
  await session.loadModel(file, {
    intraOpNumThreads: 1, interOpNumThreads: 1, executionMode: 'sequential', graphOptimizationLevel: 'all',
  });
  return session;
}

// Median and minimum microseconds of one synchronous run over `iterations` after a warm-up.
function runMicros(session, iterations) {
  const feeds = {};
  for (const m of session.inputMetadata) {
    const shape = m.shape.map((d) => (typeof d === 'number' && d > 0 ? d : 1));
    feeds[m.name] = new ort.Tensor('float32', seeded(shape.reduce((a, b) => a * b, 1)), shape);
  }
  const fetches = {};
  for (const m of session.outputMetadata) fetches[m.name] = null;
  for (let i = 0; i < Math.max(10, iterations / 10); ++i) session.run(feeds, fetches, {});
  const times = [];
  for (let i = 0; i < iterations; ++i) {
    const start = process.hrtime.bigint();
    session.run(feeds, fetches, {});
    times.push(Number(process.hrtime.bigint() - start) / 1000);
  }
  times.sort((a, b) => a - b);
  return { median: times[Math.floor(times.length / 2)], min: times[0] };
}

async function main() {
  const dir = process.argv[2];
  if (!dir) throw new Error('usage: engine_ort_bench.js GOLDEN_DIR');
  const overhead = runMicros(await open(path.join(dir, 'trivial_add.onnx')), 20000);
  console.log(`onnxruntime-node ${require('onnxruntime-node/package.json').version}, call overhead ` +
              `${overhead.median.toFixed(1)} (${overhead.min.toFixed(1)}) us (subtracted)`);
  console.log('per-run wall time, median (minimum) in us');
  for (const family of families) {
    const session = await open(path.join(dir, `family_${family}.onnx`));
    const iterations = family === 'c_depth_encoder' ? 1000 : 20000;
    const t = runMicros(session, iterations);
    const median = (t.median - overhead.median).toFixed(1), min = (t.min - overhead.min).toFixed(1);
    console.log(`${family.padEnd(18)} ${median.padStart(8)} (${min.padStart(8)})`);
  }
}

main().catch((e) => {
  console.error(e.message);
  process.exit(1);
});
