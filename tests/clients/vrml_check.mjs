#!/usr/bin/env node
// Opens VRML 2.0 files with three.js VRMLLoader (examples/jsm) in plain Node.
// Usage: node vrml_check.mjs FILE.wrl...     (run from the clients folder
// made by install_clients.sh, where node_modules/three is)
// A file whose nodes are Inlines (landmesh's scene.wrl) is checked as a scene:
// three.js ignores Inline, so each url is resolved here, must exist, and is
// loaded like a tile; every tiles/*.wrl beside the scene must be inlined once.
// FAIL (exit 1) on: parse error, any loader warning, no triangles, NaN or
// infinite coordinates, a texture that is missing or not a JPEG/PNG, a
// textured mesh without uv, uv outside [0, 1]. Exit 2 on bad usage.
// ImageTexture goes through THREE.TextureLoader -> document.createElementNS
// ('img'); a stub <img> "loads" iff the file exists and has JPEG/PNG magic.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const requested = [];
class FakeImage {
  constructor() { this.listeners = {}; this.width = 0; this.height = 0; }
  addEventListener(t, f) { (this.listeners[t] ||= []).push(f); }
  removeEventListener(t, f) { this.listeners[t] = (this.listeners[t] || []).filter((g) => g !== f); }
  set src(url) {
    this._src = url;
    let file = url;
    try { file = url.startsWith('file:') ? fileURLToPath(url) : decodeURIComponent(url); } catch {}
    const rec = { url, file, exists: false, kind: null };
    try {
      const b = fs.readFileSync(file);
      rec.exists = true;
      rec.kind = (b[0] === 0xff && b[1] === 0xd8) ? 'jpeg' : (b[0] === 0x89 && b[1] === 0x50) ? 'png' : 'unknown';
    } catch {}
    requested.push(rec);
    const ev = rec.exists && rec.kind !== 'unknown' ? 'load' : 'error';
    setTimeout(() => (this.listeners[ev] || []).slice().forEach((f) => f.call(this, { type: ev })), 0);
  }
  get src() { return this._src; }
}
globalThis.document = { createElementNS: (_ns, name) => (name === 'img' ? new FakeImage() : { style: {}, getContext: () => null }) };

const warnings = [];
const origErr = console.error;
console.warn = (...a) => warnings.push(a.map(String).join(' '));
console.error = (...a) => warnings.push('error: ' + a.map(String).join(' '));

const THREE = await import('three');
const { VRMLLoader } = await import('three/examples/jsm/loaders/VRMLLoader.js');

const files = process.argv.slice(2);
if (!files.length) { origErr('usage: vrml_check.mjs FILE.wrl...'); process.exit(2); }

// Loads one file; adds its stats to `acc`, its problems to `problems`.
async function loadOne(file, acc, problems) {
  requested.length = 0; warnings.length = 0;
  let text;
  try { text = fs.readFileSync(file, 'utf8'); } catch (e) { problems.push(`cannot read ${file}: ${e.message}`); return null; }
  let scene;
  try { scene = new VRMLLoader().parse(text, path.dirname(path.resolve(file)) + '/'); }
  catch (e) { problems.push(`${file}: parse error: ${e && e.message ? e.message : e}`); return null; }
  await new Promise((r) => setTimeout(r, 10)); // let the stub image events fire
  scene.updateMatrixWorld(true);
  scene.traverse((o) => {
    if (!o.isMesh) return;
    acc.meshes++;
    const g = o.geometry, pos = g.getAttribute('position');
    if (!pos) { problems.push(`${file}: mesh without positions`); return; }
    acc.vertices += pos.count;
    acc.triangles += (g.index ? g.index.count : pos.count) / 3;
    let bad = 0;
    for (const v of pos.array) if (!Number.isFinite(v)) bad++;
    if (bad) problems.push(`${file}: ${bad} non-finite coordinates`);
    g.computeBoundingBox(); acc.box.union(g.boundingBox.clone().applyMatrix4(o.matrixWorld));
    const mats = Array.isArray(o.material) ? o.material : [o.material];
    if (mats.some((m) => m && m.map)) {
      acc.textured++;
      const uv = g.getAttribute('uv');
      if (!uv) problems.push(`${file}: textured mesh without uv`);
      else {
        let out = 0;
        for (const v of uv.array) if (!(v >= 0 && v <= 1)) out++;
        if (out) problems.push(`${file}: ${out} uv components outside [0, 1]`);
      }
    }
  });
  for (const r of requested) {
    acc.textures.push(r);
    if (!r.exists) problems.push(`${file}: texture missing: ${r.url}`);
    else if (r.kind === 'unknown') problems.push(`${file}: texture is not JPEG/PNG: ${r.url}`);
  }
  for (const w of warnings) problems.push(`${file}: loader: ${w}`);
  return text;
}

let failed = false;
for (const file of files) {
  const acc = { meshes: 0, triangles: 0, vertices: 0, textured: 0, textures: [], box: new THREE.Box3(), inlines: 0 };
  const problems = [];
  const text = await loadOne(file, acc, problems);
  if (text !== null) {
    const urls = [...text.matchAll(/\bInline\s*\{[^}]*?\burl\s*\[?\s*"([^"]+)"/g)].map((m) => m[1]);
    const dir = path.dirname(path.resolve(file));
    for (const u of urls) {
      const f = path.resolve(dir, u);
      acc.inlines++;
      if (!fs.existsSync(f)) { problems.push(`${file}: Inline url "${u}" does not exist`); continue; }
      await loadOne(f, acc, problems);
    }
    if (urls.length) {
      const tilesDir = path.join(dir, 'tiles');
      const onDisk = fs.existsSync(tilesDir) ? fs.readdirSync(tilesDir).filter((n) => n.endsWith('.wrl')).map((n) => 'tiles/' + n) : [];
      const seen = new Map();
      for (const u of urls) seen.set(u, (seen.get(u) || 0) + 1);
      for (const t of onDisk) if (!seen.has(t)) problems.push(`${file}: ${t} is not inlined`);
      for (const [u, k] of seen) if (k > 1) problems.push(`${file}: ${u} inlined ${k} times`);
    }
    if (acc.triangles === 0) problems.push(`${file}: no triangles`);
  }
  const ok = problems.length === 0;
  if (!ok) failed = true;
  const bbox = acc.box.isEmpty() ? null : [acc.box.min.toArray().map((v) => +v.toFixed(3)), acc.box.max.toArray().map((v) => +v.toFixed(3))];
  const jpegs = acc.textures.filter((t) => t.exists && t.kind !== 'unknown').length;
  console.log(`${file}: ${ok ? 'OK' : 'FAIL'} inlines=${acc.inlines} meshes=${acc.meshes} tris=${acc.triangles} verts=${acc.vertices}` +
    ` textured=${acc.textured} textures_loaded=${jpegs}/${acc.textures.length} bbox=${JSON.stringify(bbox)}`);
  for (const p of problems.slice(0, 50)) console.log(`  PROBLEM: ${p}`);
  if (problems.length > 50) console.log(`  ... and ${problems.length - 50} more problems`);
}
process.exit(failed ? 1 : 0);
