#!/usr/bin/env node
// Reads each tile twice, as clients do: the .glb with glTF-Transform (with the
// meshoptimizer decoder, so quantized and meshopt variants work too) and the
// .wrl beside it with three.js VRMLLoader, and checks that they agree.
// Usage: node glb_vs_vrml.mjs TILE.glb[=TILE.wrl]...  (default: same name, .wrl;
//        run from the clients folder made by install_clients.sh)
// FAIL (exit 1) when: triangle counts differ; a glb vertex (node transform
// applied) has no VRML vertex within 1 mm; its glTF texture coordinate is
// not (u, 1 - v) of the VRML one (glTF v = 0 is the image's top, VRML's the
// bottom); a triangle of either file is not counter-clockwise seen from
// above (+y) in the y-up frame, i.e. would be culled as a back face. A glb
// triangle may face down only when moving its corners by the measured
// position error could flip it (a sliver whose footprint is under about
// error x perimeter, as KHR_mesh_quantization's 16-bit grid does to
// sub-millimetre slivers); those are counted and printed, not fatal.
import fs from 'node:fs';
import path from 'node:path';

globalThis.document = { createElementNS: () => ({ style: {}, addEventListener() {}, removeEventListener() {}, set src(_) {} }) };
const THREE = await import('three');
const { VRMLLoader } = await import('three/examples/jsm/loaders/VRMLLoader.js');
const { NodeIO } = await import('@gltf-transform/core');
const { ALL_EXTENSIONS } = await import('@gltf-transform/extensions');
const { MeshoptDecoder } = await import('meshoptimizer');
await MeshoptDecoder.ready;
const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({ 'meshopt.decoder': MeshoptDecoder });

const args = process.argv.slice(2);
if (!args.length) { console.error('usage: glb_vs_vrml.mjs TILE.glb[=TILE.wrl]...'); process.exit(2); }
const MM = 1e-3;
const upward = (a, b, c) => (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]); // y of (b-a)x(c-a)

let failed = false;
for (const arg of args) {
  const [glbFile, wrlArg] = arg.split('=');
  const wrlFile = wrlArg || glbFile.replace(/\.[^.]*$/, '.wrl').replace(/\/variants\/([^/.]+)\.[^/]*$/, '/tiles/$1.wrl');
  const problems = [];
  // VRML: three.js de-indexes, so every triangle corner is a vertex.
  const scene = new VRMLLoader().parse(fs.readFileSync(wrlFile, 'utf8'), path.dirname(path.resolve(wrlFile)) + '/');
  scene.updateMatrixWorld(true);
  const grid = new Map(); // (x, z) in mm -> [[x, y, z, u, v], ...] (vertices 1 mm apart exist near seams)
  let wrlTris = 0, wrlBackFacing = 0, wrlFloatSlivers = 0;
  scene.traverse((o) => {
    if (!o.isMesh) return;
    const pos = o.geometry.getAttribute('position'), uv = o.geometry.getAttribute('uv');
    const corner = (i) => new THREE.Vector3().fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld).toArray();
    for (let i = 0; i + 2 < pos.count; i += 3) {
      const t = [corner(i), corner(i + 1), corner(i + 2)];
      wrlTris++;
      if (!(upward(...t) > 0)) {
        // three.js holds the text's coordinates as float32: a sliver whose
        // footprint is below what float32 rounding can change may come out
        // clockwise. The exact (double) check is landmesh's own evaluator.
        const maxAbs = Math.max(...t.flat().map(Math.abs));
        const perimeter = [0, 1, 2].reduce((sum, k) => sum + Math.hypot(t[(k + 1) % 3][0] - t[k][0], t[(k + 1) % 3][2] - t[k][2]), 0);
        if (Math.abs(upward(...t)) > 4 * maxAbs * 2 ** -23 * perimeter) wrlBackFacing++; else wrlFloatSlivers++;
      }
      for (let k = 0; k < 3; k++) {
        const p = t[k];
        const key = `${Math.round(p[0] / MM)},${Math.round(p[2] / MM)}`;
        if (!grid.has(key)) grid.set(key, []);
        grid.get(key).push([...p, uv ? uv.getX(i + k) : NaN, uv ? uv.getY(i + k) : NaN]);
      }
    }
  });
  const lookup = (p) => {
    let best = null, bestD = Infinity;
    const kx = Math.round(p[0] / MM), kz = Math.round(p[2] / MM);
    for (let dx = -1; dx <= 1; dx++) for (let dz = -1; dz <= 1; dz++) {
      for (const q of grid.get(`${kx + dx},${kz + dz}`) || []) {
        const d = Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]);
        if (d < bestD) { bestD = d; best = q; }
      }
    }
    return [best, bestD];
  };

  const doc = await io.read(glbFile);
  let glbTris = 0, glbBackFacing = 0, glbSliverFlips = 0, far = 0, badUv = 0, worst = 0, worstUv = 0;
  for (const node of doc.getRoot().listNodes()) {
    const mesh = node.getMesh();
    if (!mesh) continue;
    const m = new THREE.Matrix4().fromArray(node.getWorldMatrix());
    for (const prim of mesh.listPrimitives()) {
      const pa = prim.getAttribute('POSITION'), ta = prim.getAttribute('TEXCOORD_0'), ia = prim.getIndices();
      const world = [], matched = [];
      for (let i = 0; i < pa.getCount(); i++) world.push(new THREE.Vector3().fromArray(pa.getElement(i, [])).applyMatrix4(m).toArray());
      for (let i = 0; i < world.length; i++) {
        const [q, d] = lookup(world[i]);
        matched.push(q);
        worst = Math.max(worst, d);
        if (!(d <= MM)) { far++; continue; }
        if (ta) {
          const [u, v] = ta.getElement(i, []);
          const e = Math.max(Math.abs(u - q[3]), Math.abs(v - (1 - q[4])));
          worstUv = Math.max(worstUv, e);
          if (!(e <= 1e-4)) badUv++;
        } else if (!Number.isNaN(q[3])) badUv++;
      }
      for (let t = 0; t + 2 < ia.getCount(); t += 3) {
        glbTris++;
        const c = [ia.getScalar(t), ia.getScalar(t + 1), ia.getScalar(t + 2)];
        if (upward(...c.map((k) => world[k])) > 0) continue;
        const exact = c.map((k) => matched[k]);
        if (exact.some((q) => !q)) { glbBackFacing++; continue; }
        // Twice the exact footprint vs what moving each corner by `worst` can change it by.
        const perimeter = [0, 1, 2].reduce((sum, k) => sum + Math.hypot(exact[(k + 1) % 3][0] - exact[k][0], exact[(k + 1) % 3][2] - exact[k][2]), 0);
        if (upward(...exact) > 2 * worst * perimeter) glbBackFacing++; else glbSliverFlips++;
      }
    }
  }
  if (glbTris !== wrlTris) problems.push(`triangles: glb ${glbTris}, wrl ${wrlTris}`);
  if (far) problems.push(`${far} glb vertices farther than 1 mm from every VRML vertex (worst ${worst.toFixed(4)} m)`);
  if (badUv) problems.push(`${badUv} glb texture coordinates are not (u, 1 - v) of the VRML ones (worst ${worstUv.toExponential(2)})`);
  if (glbBackFacing) problems.push(`${glbBackFacing} glb triangles face down (clockwise seen from +y) beyond what the position error explains`);
  if (wrlBackFacing) problems.push(`${wrlBackFacing} VRML triangles face down (clockwise seen from +y) beyond float32 rounding`);
  if (wrlFloatSlivers) console.log(`${wrlFile}: ${wrlFloatSlivers} sub-float32 slivers read clockwise by three.js (not counted)`);
  const ok = problems.length === 0;
  if (!ok) failed = true;
  console.log(`${glbFile} vs ${path.basename(wrlFile)}: ${ok ? 'OK' : 'FAIL'} tris=${glbTris} worst position ${(worst * 1000).toFixed(3)} mm, worst uv ${worstUv.toExponential(2)}` +
    (glbSliverFlips ? `, ${glbSliverFlips} sub-error slivers flipped` : ''));
  for (const p of problems) console.log(`  PROBLEM: ${p}`);
}
process.exit(failed ? 1 : 0);
