// DIR/index.html, written beside tileset.json when --formats includes
// 3dtiles: a small browser viewer for the run. It loads three.js and
// 3DTilesRendererJS (pinned versions below) from a CDN through an import map,
// opens ./tileset.json, undoes the root's east-north-up -> ECEF transform (so
// the tileset lies in a local frame: x east, y up, -z north, centred on the
// tileset's bounding sphere) and starts the camera above the centre, with
// orbit controls. Browsers do not fetch tiles from file:// pages: serve DIR,
// e.g. `python3 -m http.server` in DIR, then open http://localhost:8000/.
//
// The page exposes `window.landmeshViewer` = {tiles, camera, renderer,
// placed, errors} for scripted checks (tests/clients/tileset_check.mjs).
#pragma once

#include <string>

namespace landmesh {

// CDN versions in the import map. The browser test serves index.html with
// these URLs rewritten to the locally installed npm packages and fails when
// the installed versions differ from these.
constexpr const char* kViewerThreeVersion = "0.187.0";
constexpr const char* kViewerTilesRendererVersion = "0.5.3";

// The page's HTML. `title` (e.g. the output folder's name; empty: "landmesh
// output") is HTML-escaped.
std::string formatViewerPage(const std::string& title);

}  // namespace landmesh
