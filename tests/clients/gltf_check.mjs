#!/usr/bin/env node
// Khronos glTF-Validator (npm gltf-validator) on .glb files.
// Usage: node gltf_check.mjs FILE.glb...   (run from the clients folder made
// by install_clients.sh)
// FAIL (exit 1) on any validator error or warning, an unreadable file, no
// triangles, or a textured material whose image is not embedded JPEG/PNG.
// Infos and hints are printed, not fatal (UNSUPPORTED_EXTENSION is an info:
// the validator cannot look inside EXT_meshopt_compression streams, so such
// files are also decoded with glTF-Transform + meshoptimizer and validated
// again). Exit 2 on bad usage.
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const files = process.argv.slice(2);
if (!files.length) { console.error('usage: gltf_check.mjs FILE.glb...'); process.exit(2); }

function summarize(report) {
  const out = [];
  for (const m of report.issues.messages) {
    const sev = ['ERROR', 'WARNING', 'INFO', 'HINT'][m.severity];
    out.push({ fatal: m.severity <= 1, text: `${sev} ${m.code} ${m.pointer ?? ''}${m.offset !== undefined ? ' @' + m.offset : ''}: ${m.message}` });
  }
  return out;
}

let failed = false;
for (const file of files) {
  const problems = [], notes = [];
  let bytes;
  try { bytes = new Uint8Array(await readFile(file)); }
  catch (e) { console.log(`${file}: FAIL cannot read: ${e.message}`); failed = true; continue; }
  const report = await validator.validateBytes(bytes, {
    uri: file, maxIssues: 1000,
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}: tiles must be self-contained`)),
  });
  const info = report.info || {};
  for (const m of summarize(report)) (m.fatal ? problems : notes).push(m.text);
  if (!(info.totalTriangleCount > 0)) problems.push('no triangles');
  for (const r of info.resources || []) {
    if (r.pointer && r.pointer.startsWith('/images/') && !['image/jpeg', 'image/png'].includes(r.mimeType))
      problems.push(`${r.pointer}: image ${r.mimeType ?? 'of unknown type'}`);
    if (r.storage && r.storage !== 'glb' && r.storage !== 'buffer-view') problems.push(`${r.pointer}: stored as ${r.storage}, not embedded`);
  }
  const used = info.extensionsUsed || [];
  if (used.includes('EXT_meshopt_compression')) {
    try {
      const { NodeIO } = await import('@gltf-transform/core');
      const { ALL_EXTENSIONS } = await import('@gltf-transform/extensions');
      const { MeshoptDecoder } = await import('meshoptimizer');
      await MeshoptDecoder.ready;
      const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({ 'meshopt.decoder': MeshoptDecoder });
      const doc = await io.readBinary(bytes);
      for (const e of doc.getRoot().listExtensionsUsed()) if (e.extensionName === 'EXT_meshopt_compression') e.dispose();
      const r2 = await validator.validateBytes(await io.writeBinary(doc), { uri: file + ' (meshopt decoded)', maxIssues: 1000 });
      notes.push(`meshopt decoded: errors=${r2.issues.numErrors} warnings=${r2.issues.numWarnings} tris=${r2.info?.totalTriangleCount}`);
      for (const m of summarize(r2)) if (m.fatal) problems.push('decoded: ' + m.text);
      if (r2.info?.totalTriangleCount !== info.totalTriangleCount) problems.push(`decoded triangle count ${r2.info?.totalTriangleCount} != ${info.totalTriangleCount}`);
    } catch (e) { problems.push(`meshopt decode failed: ${e.message}`); }
  }
  const ok = problems.length === 0;
  if (!ok) failed = true;
  console.log(`${file}: ${ok ? 'OK' : 'FAIL'} errors=${report.issues.numErrors} warnings=${report.issues.numWarnings}` +
    ` infos=${report.issues.numInfos} hints=${report.issues.numHints} tris=${info.totalTriangleCount ?? '?'}` +
    ` verts=${info.totalVertexCount ?? '?'} ext=[${used.join(',')}] (validator ${report.validatorVersion})`);
  for (const n of notes) console.log(`  ${n}`);
  for (const p of problems) console.log(`  PROBLEM: ${p}`);
}
process.exit(failed ? 1 : 0);
