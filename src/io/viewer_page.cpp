#include "landmesh/io/viewer_page.hpp"

namespace landmesh {
namespace {

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

// @THREE@, @TILES@ and @TITLE@ are replaced.
constexpr const char* kPage = R"HTML(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>@TITLE@ - landmesh 3D Tiles</title>
<link rel="icon" href="data:,">
<style>
  html, body { margin: 0; height: 100%; overflow: hidden; background: #203040; font: 14px sans-serif; }
  #status { position: absolute; left: 8px; top: 8px; padding: 4px 8px; color: #fff; background: rgba(0, 0, 0, 0.5);
            border-radius: 4px; max-width: 60em; white-space: pre-wrap; pointer-events: none; }
  #status.error { background: rgba(160, 0, 0, 0.8); }
</style>
<script type="importmap">
{
  "imports": {
    "three": "https://cdn.jsdelivr.net/npm/three@@THREE@/build/three.module.js",
    "three/addons/": "https://cdn.jsdelivr.net/npm/three@@THREE@/examples/jsm/",
    "three/examples/jsm/": "https://cdn.jsdelivr.net/npm/three@@THREE@/examples/jsm/",
    "3d-tiles-renderer": "https://cdn.jsdelivr.net/npm/3d-tiles-renderer@@TILES@/build/index.js"
  }
}
</script>
</head>
<body data-title="@TITLE@">
<div id="status">@TITLE@: loading tileset.json...</div>
<script type="module">
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { TilesRenderer, WGS84_ELLIPSOID } from '3d-tiles-renderer';

const status = document.getElementById('status');
const title = document.body.dataset.title;
const viewer = { errors: [], placed: false };
window.landmeshViewer = viewer;
function fail(message) {
  viewer.errors.push(message);
  status.className = 'error';
  status.textContent = message + (location.protocol === 'file:'
    ? '\nBrowsers do not load tiles from file:// pages: run `python3 -m http.server` in this folder and open http://localhost:8000/'
    : '');
}

const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x203040);
scene.add(new THREE.HemisphereLight(0xffffff, 0x606060, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.0);
sun.position.set(1, 3, 2);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.1, 1e7);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = true;
controls.screenSpacePanning = false;
controls.maxPolarAngle = Math.PI / 2;

const tiles = new TilesRenderer(new URL('tileset.json', location.href).href);
tiles.setCamera(camera);
tiles.setResolutionFromRenderer(camera, renderer);
scene.add(tiles.group);
Object.assign(viewer, { tiles, camera, renderer, controls });
tiles.addEventListener('load-error', (e) => fail('cannot load ' + (e.url || e.tile?.content?.uri || 'a tile') + ': ' +
                                                 (e.error?.message || e.error)));

// The root's transform takes the raster frame (x east, y north, z up) to
// earth-centred coordinates; undo it at the tileset's centre so that x is
// east, y up and -z north, with the centre at the origin.
function place() {
  const sphere = new THREE.Sphere();
  if (!tiles.getBoundingSphere(sphere)) return false;
  const m = new THREE.Matrix4().makeRotationX(-Math.PI / 2);
  if (sphere.center.length() > 1e6) {
    const c = {};
    WGS84_ELLIPSOID.getPositionToCartographic(sphere.center, c);
    m.multiply(WGS84_ELLIPSOID.getEastNorthUpFrame(c.lat, c.lon, c.height, new THREE.Matrix4()).invert());
    viewer.cartographic = { lonDeg: c.lon * 180 / Math.PI, latDeg: c.lat * 180 / Math.PI, height: c.height };
  } else {
    m.multiply(new THREE.Matrix4().makeTranslation(-sphere.center.x, -sphere.center.y, -sphere.center.z));
  }
  m.decompose(tiles.group.position, tiles.group.quaternion, tiles.group.scale);
  tiles.group.updateMatrixWorld(true);
  const r = Math.max(sphere.radius, 1);
  camera.near = r / 1000;
  camera.far = r * 100;
  camera.position.set(0, 1.6 * r, 0.8 * r);
  camera.updateProjectionMatrix();
  controls.target.set(0, 0, 0);
  controls.maxDistance = r * 20;
  controls.update();
  viewer.radius = r;
  return true;
}

function resize() {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  tiles.setResolutionFromRenderer(camera, renderer);
}
window.addEventListener('resize', resize);

renderer.setAnimationLoop(() => {
  if (!viewer.placed && tiles.root && place()) {
    viewer.placed = true;
    if (!viewer.errors.length) status.textContent = title + ': drag to orbit, right-drag to pan, wheel to zoom';
  }
  controls.update();
  camera.updateMatrixWorld();
  tiles.update();
  renderer.render(scene, camera);
});
</script>
</body>
</html>
)HTML";

void replaceAll(std::string* s, const std::string& from, const std::string& to) {
  for (std::size_t at = s->find(from); at != std::string::npos; at = s->find(from, at + to.size()))
    s->replace(at, from.size(), to);
}

}  // namespace

std::string formatViewerPage(const std::string& title) {
  std::string page = kPage;
  replaceAll(&page, "@THREE@", kViewerThreeVersion);
  replaceAll(&page, "@TILES@", kViewerTilesRendererVersion);
  replaceAll(&page, "@TITLE@", htmlEscape(title.empty() ? "landmesh output" : title));
  return page;
}

}  // namespace landmesh
