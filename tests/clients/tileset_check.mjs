#!/usr/bin/env node
// Opens a landmesh 3D Tiles output (OUTDIR/tileset.json, tiles/**/*.glb,
// index.html) in a real browser: Debian's Chromium (headless, WebGL through
// SwiftShader) driven by playwright-core, three.js + 3DTilesRendererJS.
// Usage: node tileset_check.mjs [--dsm DSM.tif] [--textured] [--size WxH] OUTDIR
//        (run from the clients folder made by install_clients.sh)
// Serves on 127.0.0.1 (random port, with Content-Length): /lib/ -> ./node_modules,
// /data/ -> OUTDIR (index.html with its CDN import map rewritten to /lib/),
// /check.html -> a blank page with an import map to /lib/.
// FAIL (exit 1, reasons printed) on:
//  - tileset.json unreadable, not 3D Tiles 1.1, a content uri whose file is missing
//  - any page error, console error, failed or 4xx/5xx request, request to
//    another host, tile load error
//  - containment: any vertex of any tile (every content of the tileset, loaded
//    with three.js GLTFLoader and turned z-up as 3D Tiles does) outside its
//    tile's bounding box (1e-4 m slack for float32); and any
//    3DTilesRendererJS TilesetValidationPlugin warning (vertex outside its
//    tile's or an ancestor's volume) for the tiles the views load
//  - no triangles; a textured material whose image did not load; with
//    --textured, a tile without a texture
//  - a view that is blank (under 1% of the pixels differ from the background,
//    near view: under 50%, or fewer than 16 colours)
//  - the LOD switch: a far view (whole tileset framed) must show only parent
//    tiles (tiles/lodL/R_C.glb), a near view (camera close above the ground
//    at the centre) must show leaf tiles (tiles/R_C.glb)
//  - with --dsm: a tile not at its place: every leaf's vertices (glb
//    positions through the chain of transforms from the root, 3D Tiles'
//    rule, to ECEF -> longitude, latitude, ellipsoidal height) must match
//    gdaltransform -t_srs EPSG:4979 (through PROJ, the DSM's vertical datum
//    applied) of the same vertex of the tile's OBJ twin (the run must write
//    obj too) within 1 cm horizontally and 1 cm in height
//  - index.html (when present): with its import map pointed at the local
//    three / 3d-tiles-renderer (which must be the versions it pins), it
//    loads without errors, places the tileset and renders non-blank
// Screenshots: OUTDIR/.landmesh/clients/tileset_far.png, tileset_near.png, index_html.png.
// Exit 2 on bad usage.
import http from 'node:http';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const opt = { dsm: null, textured: false, size: '800x600' };
const rest = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--dsm') opt.dsm = args[++i];
  else if (args[i] === '--textured') opt.textured = true;
  else if (args[i] === '--size') opt.size = args[++i];
  else rest.push(args[i]);
}
if (rest.length !== 1) { console.error('usage: tileset_check.mjs [--dsm DSM.tif] [--textured] [--size WxH] OUTDIR'); process.exit(2); }
const out = path.resolve(rest[0]);
const [W, H] = opt.size.split('x').map(Number);
const shots = path.join(out, '.landmesh', 'clients');
const problems = [];
const problem = (p) => { problems.push(p); console.log('  PROBLEM: ' + p); };
const note = (s) => console.log('  ' + s);
const BG = [0x20, 0x30, 0x40];

// ---- tileset.json, read here ------------------------------------------------
let tileset;
try { tileset = JSON.parse(fs.readFileSync(path.join(out, 'tileset.json'), 'utf8')); }
catch (e) { console.log(`tileset_check: FAIL cannot read ${out}/tileset.json: ${e.message}`); process.exit(1); }
if (tileset.asset?.version !== '1.1') problem(`asset.version ${tileset.asset?.version}, expected 1.1`);
// Column-major 4 x 4 (3D Tiles' order).
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
const mul = (a, b) => { const c = new Array(16).fill(0);
  for (let col = 0; col < 4; col++) for (let row = 0; row < 4; row++) for (let k = 0; k < 4; k++) c[4 * col + row] += a[4 * k + row] * b[4 * col + k];
  return c; };
const apply = (m, [x, y, z]) => [m[0] * x + m[4] * y + m[8] * z + m[12], m[1] * x + m[5] * y + m[9] * z + m[13], m[2] * x + m[6] * y + m[10] * z + m[14]];
// Each content with its box (in its tile's frame), the map from that frame to
// the root's (toRoot) and to ECEF (toEcef): the product of the transforms
// from the root down, as 3D Tiles composes them.
const contents = []; // {uri, box, leaf, depth, toRoot, toEcef}
(function walk(t, depth, toRoot, toEcef) {
  const own = t.transform || IDENTITY;
  const r = depth === 0 ? IDENTITY : mul(toRoot, own), e = mul(toEcef, own);
  if (t.content?.uri) contents.push({ uri: t.content.uri, box: t.boundingVolume?.box, leaf: !t.children?.length, depth, toRoot: r, toEcef: e });
  if (!t.boundingVolume?.box) problem(`a tile at depth ${depth} (${t.content?.uri ?? 'no content'}) has no box`);
  for (const c of t.children || []) walk(c, depth + 1, r, e);
})(tileset.root, 0, IDENTITY, IDENTITY);
for (const c of contents) if (!fs.existsSync(path.join(out, c.uri))) problem(`content ${c.uri} does not exist`);
const leafRe = /^tiles\/[0-9]+_[0-9]+\.glb$/, parentRe = /^tiles\/lod[0-9]+\/[0-9]+_[0-9]+\.glb$/;
for (const c of contents) if (!(c.leaf ? leafRe : parentRe).test(c.uri)) problem(`${c.leaf ? 'leaf' : 'parent'} tile named ${c.uri}`);
note(`tileset.json: ${contents.length} tiles (${contents.filter((c) => c.leaf).length} leaves), depth ${Math.max(...contents.map((c) => c.depth))}, ` +
     `root geometricError ${tileset.root.geometricError}`);

// ---- geographic place --------------------------------------------------------
function ecefToGeo([x, y, z]) {
  const a = 6378137.0, e2 = 6.69437999014e-3, b = a * Math.sqrt(1 - e2);
  const lon = Math.atan2(y, x), p = Math.hypot(x, y);
  let lat = Math.atan2(z, p * (1 - e2)), h = 0;
  for (let i = 0; i < 10; i++) {
    const n = a / Math.sqrt(1 - e2 * Math.sin(lat) ** 2);
    h = p / Math.cos(lat) - n;
    lat = Math.atan2(z, p * (1 - e2 * n / (n + h)));
  }
  return { lon: lon * 180 / Math.PI, lat: lat * 180 / Math.PI, h, b };
}
// A plain glb's positions (float32 + node translation), glTF y-up.
function glbPositions(file) {
  const b = fs.readFileSync(file);
  const jsonLength = b.readUInt32LE(12), doc = JSON.parse(b.subarray(20, 20 + jsonLength).toString('utf8'));
  const node = doc.nodes[0];
  if (node.mesh === undefined) return [];
  const acc = doc.accessors[doc.meshes[0].primitives[0].attributes.POSITION];
  if (acc.componentType !== 5126) throw new Error(`${file}: positions are not float32 (a compressed run?)`);
  const view = doc.bufferViews[acc.bufferView], stride = view.byteStride || 12;
  const at = 20 + jsonLength + 8 + (view.byteOffset || 0) + (acc.byteOffset || 0), t = node.translation || [0, 0, 0];
  const out = [];
  for (let i = 0; i < acc.count; i++) out.push([0, 1, 2].map((k) => t[k] + b.readFloatLE(at + i * stride + 4 * k)));
  return out;
}
const objVertices = (file) => fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.startsWith('v ')).map((l) => l.split(/\s+/).slice(1, 4).map(Number));
if (opt.dsm) {
  try {
    const info = JSON.parse(execFileSync('gdalinfo', ['-json', opt.dsm], { encoding: 'utf8', maxBuffer: 64 << 20 }));
    const gt = info.geoTransform;
    const report = JSON.parse(fs.readFileSync(path.join(out, 'report.json'), 'utf8'));
    const [x0, y0] = report.origin;
    // Up to 64 vertices of every leaf: through the tileset's transforms, and through gdaltransform.
    const samples = [];
    for (const c of contents.filter((c) => c.leaf)) {
      const obj = path.join(out, c.uri.replace(/\.glb$/, '.obj'));
      if (!fs.existsSync(obj)) { problem(`place check: ${c.uri} has no OBJ twin (run with --formats obj,3dtiles)`); continue; }
      const g = glbPositions(path.join(out, c.uri)), v = objVertices(obj);
      if (g.length !== v.length) { problem(`place check: ${c.uri} has ${g.length} vertices, its OBJ ${v.length}`); continue; }
      const step = Math.max(1, Math.floor(g.length / 64));
      for (let i = 0; i < g.length; i += step) samples.push({ uri: c.uri, ecef: apply(c.toEcef, [g[i][0], -g[i][2], g[i][1]]), v: v[i] });
    }
    // gdaltransform reads pixel coordinates of the DSM: E = gt0 + px gt1, N = gt3 + py gt5.
    const input = samples.map(({ v }) => `${(x0 + v[0] - gt[0]) / gt[1]} ${(y0 + v[1] - gt[3]) / gt[5]} ${v[2]}`).join('\n') + '\n';
    const truth = execFileSync('gdaltransform', ['-t_srs', 'EPSG:4979', opt.dsm], { input, encoding: 'utf8', maxBuffer: 64 << 20 })
      .trim().split('\n').map((l) => l.trim().split(/\s+/).map(Number)); // lon lat h (GIS order)
    let worstH = 0, worstV = 0, worstAt = '';
    samples.forEach((s, i) => {
      const p = ecefToGeo(s.ecef), [lon, lat, h] = truth[i];
      const dh = Math.hypot((p.lon - lon) * Math.PI / 180 * 6378137 * Math.cos(lat * Math.PI / 180), (p.lat - lat) * Math.PI / 180 * 6378137);
      if (dh > worstH) { worstH = dh; worstAt = `${s.uri} lon ${p.lon.toFixed(8)} lat ${p.lat.toFixed(8)} (gdaltransform ${lon.toFixed(8)} ${lat.toFixed(8)})`; }
      worstV = Math.max(worstV, Math.abs(p.h - h));
    });
    const c0 = samples.length ? ecefToGeo(samples[0].ecef) : null;
    note(`place: ${samples.length} vertices of ${contents.filter((c) => c.leaf).length} leaves against gdaltransform -t_srs EPSG:4979: ` +
         `worst ${worstH.toFixed(4)} m horizontally, ${worstV.toFixed(4)} m in height` +
         (c0 ? `; e.g. lon ${c0.lon.toFixed(7)} lat ${c0.lat.toFixed(7)} h ${c0.h.toFixed(3)} (datum ${report.georeference?.vertical_crs})` : ''));
    if (!samples.length) problem('place check: no vertex to check');
    if (!(worstH <= 0.01)) problem(`place: a vertex lands ${worstH.toFixed(3)} m from its place: ${worstAt}`);
    if (!(worstV <= 0.01)) problem(`place: a vertex lands ${worstV.toFixed(3)} m above or below its ellipsoidal height`);
  } catch (e) { problem(`place check: ${e.message.split('\n')[0]}`); }
}

// ---- server ------------------------------------------------------------------
const libs = path.join(HERE, 'node_modules');
const version = (p) => JSON.parse(fs.readFileSync(path.join(libs, p, 'package.json'), 'utf8')).version;
const installed = { three: version('three'), '3d-tiles-renderer': version('3d-tiles-renderer') };
const importMap = `<script type="importmap">{"imports": {"three": "/lib/three/build/three.module.js", "three/addons/": "/lib/three/examples/jsm/",
  "three/examples/jsm/": "/lib/three/examples/jsm/", "3d-tiles-renderer": "/lib/3d-tiles-renderer/build/index.js"}}</script>`;
const checkHtml = `<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">
<style>html,body{margin:0;overflow:hidden;background:#203040}</style>${importMap}</head><body></body></html>`;
let indexHtml = null;
if (fs.existsSync(path.join(out, 'index.html'))) {
  indexHtml = fs.readFileSync(path.join(out, 'index.html'), 'utf8');
  const pinned = {};
  indexHtml = indexHtml.replace(/https:\/\/cdn\.jsdelivr\.net\/npm\/(three|3d-tiles-renderer)@([^/]+)\//g, (_, name, v) => {
    (pinned[name] ||= new Set()).add(v);
    return `/lib/${name}/`;
  });
  for (const name of Object.keys(installed)) {
    const v = [...(pinned[name] || [])];
    if (v.length !== 1) problem(`index.html: import map pins ${name} ${v.length ? 'at ' + v.join(', ') : 'nowhere'} (expected one version)`);
    else if (v[0] !== installed[name]) problem(`index.html pins ${name}@${v[0]} but ${installed[name]} is installed here: the check would test another version`);
  }
  const map = indexHtml.match(/<script type="importmap">([\s\S]*?)<\/script>/);
  if (!map) problem('index.html: no import map');
  else if (/https?:/.test(map[1])) problem(`index.html: import map URLs not served locally: ${map[1].match(/https?:[^"]+/g).join(' ')}`);
}
const mime = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.html': 'text/html', '.json': 'application/json',
  '.glb': 'model/gltf-binary', '.png': 'image/png', '.jpg': 'image/jpeg', '.wasm': 'application/wasm' };
const httpErrors = [];
const server = http.createServer((req, res) => {
  const u = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  const send = (body, type) => {
    res.writeHead(200, { 'Content-Type': type, 'Content-Length': Buffer.byteLength(body), 'Cache-Control': 'no-store' });
    res.end(body);
  };
  if (u === '/check.html') return send(checkHtml, 'text/html');
  if (u === '/data/index.html' && indexHtml !== null) return send(indexHtml, 'text/html');
  const root = u.startsWith('/lib/') ? libs : u.startsWith('/data/') ? out : null;
  const fp = root && path.join(root, path.normalize(u.slice(root === libs ? 5 : 6)).replace(/^(\.\.[/\\])+/, ''));
  if (!fp || !fs.existsSync(fp) || fs.statSync(fp).isDirectory()) {
    res.writeHead(404, { 'Content-Length': 9 }); res.end('not found');
    httpErrors.push('404 ' + u); return;
  }
  send(fs.readFileSync(fp), mime[path.extname(fp).toLowerCase()] || 'application/octet-stream');
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const origin = `http://127.0.0.1:${server.address().port}`;

// ---- in the page -------------------------------------------------------------
// Runs in Chromium: sets up three.js + TilesRenderer on /data/tileset.json.
async function pageSetup({ W, H, contents }) {
  const THREE = await import('three');
  const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
  const { TilesRenderer, WGS84_ELLIPSOID } = await import('3d-tiles-renderer');
  const { TilesetValidationPlugin } = await import('/lib/3d-tiles-renderer/src/three/plugins/TilesetValidationPlugin.js');
  const S = window.S = { THREE, errors: [], warnings: [], loaded: [] };
  const text = (a) => a.map((x) => (x && x.message) ? x.message : String(x)).join(' ');
  const ow = console.warn, oe = console.error;
  console.warn = (...a) => { S.warnings.push(text(a)); ow(...a); };
  console.error = (...a) => { S.errors.push(text(a)); oe(...a); };
  const frame = () => new Promise((r) => requestAnimationFrame(r));

  // Every tile's content, in its tile's frame (glTF y-up -> 3D Tiles z-up: (x, y, z) -> (x, -z, y)), against its box.
  const loader = new GLTFLoader();
  const containment = [];
  let triangles = 0, textured = 0, untextured = 0, texturesNotLoaded = 0;
  for (const c of contents) {
    const gltf = await loader.loadAsync('/data/' + c.uri);
    gltf.scene.updateMatrixWorld(true);
    const b = c.box, ctr = new THREE.Vector3(b[0], b[1], b[2]);
    const axes = [0, 1, 2].map((k) => new THREE.Vector3(b[3 + 3 * k], b[4 + 3 * k], b[5 + 3 * k]));
    let worst = 0, worstAxis = -1, n = 0, outside = 0;
    const p = new THREE.Vector3(), q = new THREE.Vector3();
    gltf.scene.traverse((o) => {
      if (!o.isMesh) return;
      const g = o.geometry, pos = g.getAttribute('position');
      triangles += (g.index ? g.index.count : pos.count) / 3;
      const mats = Array.isArray(o.material) ? o.material : [o.material];
      for (const m of mats) {
        if (m.map) { textured++; if (!(m.map.image?.width > 0)) texturesNotLoaded++; } else untextured++;
      }
      for (let i = 0; i < pos.count; i++) {
        p.fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld);
        q.set(p.x, -p.z, p.y).sub(ctr);
        n++;
        let bad = false;
        axes.forEach((a, k) => {
          const len = a.length();
          const over = Math.abs(q.dot(a)) / len - len; // metres beyond the face
          if (over > 1e-4) bad = true;
          if (over > worst) { worst = over; worstAxis = k; }
        });
        if (bad) outside++;
      }
    });
    if (outside) containment.push(`${c.uri}: ${outside}/${n} vertices outside its box, up to ${worst.toFixed(4)} m along ${'xyz'[worstAxis]}`);
    S.maxOvershoot = Math.max(S.maxOvershoot || 0, worst);
  }

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1); renderer.setSize(W, H);
  document.body.appendChild(renderer.domElement);
  const gl = renderer.getContext(), dbg = gl.getExtension('WEBGL_debug_renderer_info');
  const webgl = `${gl.getParameter(gl.VERSION)} / ${dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER)}`;
  const scene = new THREE.Scene(); scene.background = new THREE.Color(0x203040);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x606060, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.0); sun.position.set(1, 3, 2); scene.add(sun);
  const camera = new THREE.PerspectiveCamera(45, W / H, 0.01, 1e8);
  const tiles = new TilesRenderer('/data/tileset.json');
  tiles.registerPlugin(new TilesetValidationPlugin());
  tiles.addEventListener('load-error', (e) => S.errors.push(`tile load error ${e.url || e.tile?.content?.uri || ''}: ${e.error?.message || e.error}`));
  tiles.addEventListener('load-model', (e) => S.loaded.push(e.tile.content?.uri));
  tiles.setCamera(camera); tiles.setResolutionFromRenderer(camera, renderer);
  scene.add(tiles.group);
  for (let i = 0; i < 600 && !tiles.root; i++) { tiles.update(); await frame(); }
  if (!tiles.root) throw new Error('the root tileset did not load');
  // Local frame: x east, y up, -z north, at the centre (the ENU -> ECEF transform undone).
  const s0 = new THREE.Sphere(); tiles.getBoundingSphere(s0);
  const M = new THREE.Matrix4().makeRotationX(-Math.PI / 2);
  let geo = null;
  if (s0.center.length() > 1e6) {
    const cart = {}; WGS84_ELLIPSOID.getPositionToCartographic(s0.center, cart);
    geo = { lonDeg: cart.lon * 180 / Math.PI, latDeg: cart.lat * 180 / Math.PI, height: cart.height };
    M.multiply(WGS84_ELLIPSOID.getEastNorthUpFrame(cart.lat, cart.lon, cart.height, new THREE.Matrix4()).invert());
  } else M.multiply(new THREE.Matrix4().makeTranslation(-s0.center.x, -s0.center.y, -s0.center.z));
  M.decompose(tiles.group.position, tiles.group.quaternion, tiles.group.scale);
  tiles.group.updateMatrixWorld(true);
  const s = s0.clone().applyMatrix4(tiles.group.matrixWorld);
  Object.assign(S, { renderer, scene, camera, tiles, gl, sphere: s, frame });
  return { webgl, geo, radius: s.radius, containment, triangles, textured, untextured, texturesNotLoaded, maxOvershoot: S.maxOvershoot };
}

// Runs in Chromium: camera at `eye` looking at `at`, both in the root tile's
// frame (east, north, up at its centre), through the root transform into the scene.
async function pageView({ eye, at, T }) {
  const { THREE, renderer, scene, camera, tiles, frame } = window.S;
  const toWorld = (v) => new THREE.Vector3(...v).applyMatrix4(new THREE.Matrix4().fromArray(T)).applyMatrix4(tiles.group.matrixWorld);
  const e = toWorld(eye), a = toWorld(at);
  camera.position.copy(e); camera.up.set(0, 1, 0); camera.lookAt(a);
  const d = e.distanceTo(a);
  camera.near = Math.max(d / 1000, 0.01); camera.far = d * 10 + window.S.sphere.radius * 4;
  camera.updateProjectionMatrix(); camera.updateMatrixWorld();
  // Settled: nothing loading and the same tiles shown for 30 frames and 1 s (parsing and
  // the REPLACE swap trail the downloads by a few frames).
  let stable = 0, shown = '', since = performance.now();
  for (let i = 0; i < 3000 && !(stable >= 30 && performance.now() - since > 1000); i++) {
    tiles.update(); renderer.render(scene, camera); await frame();
    const now = [...tiles.visibleTiles].map((t) => t.content?.uri).sort().join(' ');
    if (tiles.loadProgress === 1 && !tiles.isLoading && now === shown) stable++;
    else { stable = 0; since = performance.now(); }
    shown = now;
  }
  renderer.render(scene, camera);
  let triangles = 0, texturesNotLoaded = 0, textures = 0;
  tiles.group.traverse((o) => {
    if (!o.isMesh || !o.visible) return;
    let v = true; for (let p = o; p; p = p.parent) v &&= p.visible;
    if (!v) return;
    const g = o.geometry;
    triangles += (g.index ? g.index.count : g.getAttribute('position').count) / 3;
    for (const m of Array.isArray(o.material) ? o.material : [o.material]) if (m.map) { textures++; if (!(m.map.image?.width > 0)) texturesNotLoaded++; }
  });
  const traversal = [];
  tiles.traverse((t) => {
    if (t.content?.uri) traversal.push(`${t.content.uri} error ${(+t.traversal?.error).toFixed(1)} px at ${(+t.traversal?.distanceFromCamera).toFixed(1)} m` +
      `${t.traversal?.inFrustum ? '' : ' out of view'}${t.traversal?.used ? ' used' : ''}${t.traversal?.visible ? ' visible' : ''} load state ${t.internal?.loadingState}`);
  }, null);
  return { traversal, settled: stable >= 30, visible: [...tiles.visibleTiles].map((t) => t.content?.uri ?? null), triangles, textures, texturesNotLoaded,
           camera: camera.position.toArray().map((x) => +x.toFixed(2)) };
}

// Runs in Chromium: pixel statistics of a PNG screenshot (base64).
async function pagePixels({ b64, bg }) {
  const img = new Image(); img.src = 'data:image/png;base64,' + b64; await img.decode();
  const c = document.createElement('canvas'); c.width = img.width; c.height = img.height;
  const g = c.getContext('2d'); g.drawImage(img, 0, 0);
  const px = g.getImageData(0, 0, c.width, c.height).data;
  let fg = 0; const colours = new Set();
  for (let i = 0; i < px.length; i += 4) {
    if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 24) {
      fg++; colours.add((px[i] >> 4) << 8 | (px[i + 1] >> 4) << 4 | (px[i + 2] >> 4));
    }
  }
  return { coverage: fg / (c.width * c.height), colours: colours.size };
}

// ---- drive -------------------------------------------------------------------
const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'landmesh-chromium-'));
const t0 = Date.now();
let ctx;
const watch = (page, label) => {
  const log = { errors: [], warnings: [] };
  page.on('console', (m) => {
    if (/GPU stall due to ReadPixels|Automatic fallback to software WebGL/.test(m.text())) return;
    if (m.type() === 'error') log.errors.push(m.text());
    if (m.type() === 'warning') log.warnings.push(m.text());
  });
  page.on('pageerror', (e) => problem(`${label}: page error: ${e.message}`));
  // ERR_ABORTED: 3DTilesRendererJS cancels downloads of tiles the camera no longer needs.
  page.on('requestfailed', (r) => { if (r.failure()?.errorText !== 'net::ERR_ABORTED') problem(`${label}: request failed: ${r.url()} ${r.failure()?.errorText}`); });
  page.on('response', (r) => { if (r.status() >= 400) problem(`${label}: HTTP ${r.status()} ${r.url()}`); });
  return log;
};
const shoot = async (page, name) => {
  fs.mkdirSync(shots, { recursive: true });
  const file = path.join(shots, name);
  const buf = await page.screenshot({ path: file });
  return { file, ...(await page.evaluate(pagePixels, { b64: buf.toString('base64'), bg: BG })) };
};
try {
  ctx = await chromium.launchPersistentContext(userDir, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: W, height: H },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
      '--disable-extensions', '--disable-default-apps'],
  });
  // Nothing leaves localhost (CI has no internet; a CDN URL left in a page is a problem).
  await ctx.route('**/*', (r) => {
    if (r.request().url().startsWith(origin + '/') || r.request().url().startsWith('data:')) return r.continue();
    problem(`request to another host: ${r.request().url()}`);
    return r.abort();
  });
  const page = await ctx.newPage();
  const log = watch(page, 'tileset');
  await page.goto(`${origin}/check.html`);
  const setup = await page.evaluate(pageSetup, { W, H, contents });
  note(`browser: ${setup.webgl}; launched and all ${contents.length} tiles read in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  note(`tiles: ${setup.triangles} triangles, ${setup.textured} textured / ${setup.untextured} untextured materials; ` +
       `largest vertex overshoot of a box ${setup.maxOvershoot.toExponential(2)} m; 3DTilesRendererJS places the centre at ` +
       (setup.geo ? `lon ${setup.geo.lonDeg.toFixed(6)} lat ${setup.geo.latDeg.toFixed(6)} h ${setup.geo.height.toFixed(1)}` : 'no geographic place'));
  for (const c of setup.containment) problem('containment: ' + c);
  if (!(setup.triangles > 0)) problem('no triangles in any tile');
  if (setup.texturesNotLoaded) problem(`${setup.texturesNotLoaded} textures not loaded`);
  if (opt.textured && setup.untextured) problem(`--textured: ${setup.untextured} materials without a texture`);
  if (opt.textured && !setup.textured) problem('--textured: no texture in any tile');

  // Views, in the raster frame: far = the whole tileset framed from above and south; near = close above the centre.
  // (In the root's frame: each tile's box centre through its toRoot.)
  const rb = tileset.root.boundingVolume.box;
  const ctr = [rb[0], rb[1], rb[2]], half = Math.hypot(rb[3], rb[7], rb[11]);
  const leaves = contents.filter((c) => c.leaf).map((c) => ({ ...c, centre: apply(c.toRoot, [c.box[0], c.box[1], c.box[2]]) }));
  const under = leaves.reduce((best, c) => (Math.hypot(c.centre[0] - ctr[0], c.centre[1] - ctr[1]) <
                                            Math.hypot(best.centre[0] - ctr[0], best.centre[1] - ctr[1]) ? c : best), leaves[0]);
  // Close enough that the parent of the leaf under the centre refines (3DTilesRendererJS errorTarget 16 px, 45 degree fov).
  let minParentError = Infinity;
  (function walk(t) { if (t.children?.length && t.children.some((c) => !c.children?.length)) minParentError = Math.min(minParentError, t.geometricError);
    for (const c of t.children || []) walk(c); })(tileset.root);
  const refineAt = minParentError * H / (2 * Math.tan(Math.PI / 8) * 16);
  const nearD = Math.max(1, Math.min(refineAt / 2, under.box[3]));
  const ground = under.centre[2] + under.box[11];
  const views = [
    { name: 'far', eye: [ctr[0], ctr[1] - half * 1.56, ctr[2] + half * 2.08], at: ctr, minCoverage: 0.01 },
    { name: 'near', eye: [under.centre[0], under.centre[1] - nearD * 0.3, ground + nearD], at: under.centre, minCoverage: 0.5 },
  ];
  const seen = {};
  let validationRounding = 0;
  for (const v of views) {
    const r = await page.evaluate(pageView, { eye: v.eye, at: v.at, T: tileset.root.transform || IDENTITY });
    const px = await shoot(page, `tileset_${v.name}.png`);
    const leafN = r.visible.filter((u) => leafRe.test(u || '')).length, parentN = r.visible.filter((u) => parentRe.test(u || '')).length;
    seen[v.name] = { leafN, parentN, traversal: r.traversal };
    note(`${v.name} view (camera ${v.eye.map((x) => x.toFixed(1)).join(', ')} in the root's frame): ${r.visible.length} tiles shown, ${leafN} leaves, ` +
         `${parentN} parents [${r.visible.slice(0, 6).join(' ')}${r.visible.length > 6 ? ' ...' : ''}]; ${r.triangles} triangles, ` +
         `${r.textures} textures; ${(px.coverage * 100).toFixed(1)}% drawn, ${px.colours} colours -> ${px.file}`);
    if (!r.settled) problem(`${v.name} view: tiles still loading after 3000 frames`);
    if (!(r.triangles > 0)) problem(`${v.name} view: no triangles shown`);
    if (r.texturesNotLoaded) problem(`${v.name} view: ${r.texturesNotLoaded} textures not loaded`);
    if (px.coverage < v.minCoverage || px.colours < 16) problem(`${v.name} view: blank render (${(px.coverage * 100).toFixed(1)}% of pixels drawn, ${px.colours} colours)`);
  }
  if (!(seen.far.parentN > 0 && seen.far.leafN === 0)) problem(`LOD: the far view shows ${seen.far.leafN} leaves and ${seen.far.parentN} parents (expected parents only)`);
  if (!(seen.near.leafN > 0)) for (const t of seen.near.traversal) note('  near view: ' + t);
  if (!(seen.near.leafN > 0)) problem(`LOD: the near view (${nearD.toFixed(1)} m above the ground) shows no leaf tile`);
  if (seen.far.parentN > 0 && seen.far.leafN === 0 && seen.near.leafN > 0) note(`LOD switch: far view parents only, near view ${seen.near.leafN} leaves`);
  const info = await page.evaluate(() => ({ errors: window.S.errors, warnings: window.S.warnings, loaded: window.S.loaded.length }));
  note(`3DTilesRendererJS loaded ${info.loaded} tile contents over the views`);
  for (const w of new Set([...info.warnings, ...log.warnings])) {
    if (/tiles versions at 1\.1 or higher have limited support/.test(w)) continue;
    // The plugin's slack is 1e-7 m; float32 positions on a box face round up to ~1e-6 m out.
    const m = w.match(/^TilesetValidationPlugin: .* at most ([0-9.e+-]+)m outside/);
    if (m && +m[1] <= 1e-4) { validationRounding = Math.max(validationRounding, +m[1]); continue; }
    problem(m ? 'containment: ' + w : 'warning: ' + w);
  }
  if (validationRounding) note(`TilesetValidationPlugin: vertices up to ${validationRounding.toExponential(2)} m outside boxes (float32 rounding, within the 1e-4 m slack)`);
  for (const e of new Set([...info.errors, ...log.errors])) problem('error: ' + e);
  await page.close();

  // index.html, served from OUTDIR with the import map on the local modules.
  if (indexHtml === null) problem('no index.html beside tileset.json');
  else {
    const p2 = await ctx.newPage();
    const log2 = watch(p2, 'index.html');
    await p2.goto(`${origin}/data/index.html`);
    try {
      await p2.waitForFunction(() => {
        const v = window.landmeshViewer;
        if (!v || v.errors.length) return !!v;
        if (!v.placed || v.tiles.loadProgress !== 1 || v.tiles.isLoading) { window.__stable = 0; return false; }
        return ++window.__stable >= 15;
      }, null, { timeout: 120000, polling: 'raf' });
      const st = await p2.evaluate(() => {
        const v = window.landmeshViewer;
        let triangles = 0;
        v.tiles.group.traverse((o) => { if (o.isMesh) triangles += (o.geometry.index ? o.geometry.index.count : o.geometry.getAttribute('position').count) / 3; });
        return { errors: v.errors, triangles, radius: v.radius, shown: v.tiles.visibleTiles.size, status: document.getElementById('status').textContent };
      });
      const px = await shoot(p2, 'index_html.png');
      note(`index.html: ${st.shown} tiles shown, ${st.triangles} triangles, "${st.status}"; ${(px.coverage * 100).toFixed(1)}% drawn, ${px.colours} colours -> ${px.file}`);
      for (const e of st.errors) problem('index.html: ' + e);
      if (!(st.triangles > 0)) problem('index.html: no triangles');
      if (px.coverage < 0.01 || px.colours < 16) problem(`index.html: blank render (${(px.coverage * 100).toFixed(1)}% drawn, ${px.colours} colours)`);
    } catch (e) { problem(`index.html: did not finish loading: ${e.message.split('\n')[0]}`); }
    for (const w of new Set(log2.warnings)) if (!/tiles versions at 1\.1 or higher have limited support/.test(w)) problem('index.html: warning: ' + w);
    for (const e of new Set(log2.errors)) problem('index.html: error: ' + e);
    await p2.close();
  }
} catch (e) {
  problem('driver: ' + e.message.split('\n')[0]);
} finally {
  if (ctx) await ctx.close().catch(() => {});
  server.close();
  fs.rmSync(userDir, { recursive: true, force: true });
}
for (const e of new Set(httpErrors)) problem('http ' + e);
const ok = problems.length === 0;
console.log(`tileset_check: ${ok ? 'PASS' : 'FAIL'} (${out}, ${((Date.now() - t0) / 1000).toFixed(1)} s${ok ? '' : ', ' + problems.length + ' problems'})`);
process.exit(ok ? 0 : 1);
