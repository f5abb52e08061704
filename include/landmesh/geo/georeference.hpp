// Where a DSM's (easting, northing, height) lie on the Earth: the PROJ
// transformation from the DSM's CRS (projected, with a vertical datum or
// not) to earth-centred, earth-fixed WGS 84 (EPSG:4978), for 3D Tiles.
//
// This is an adapter: PROJ types stay inside src/geo/georeference.cpp.
// Resolving the transformation happens once, before any work, and turns
// every problem into a kBadInput Status of one line naming the file or
// option (no CRS, an unknown CRS, a missing geoid grid). Projecting points
// afterwards is safe from any number of threads at once (each thread keeps
// its own PROJ context).
//
// Heights: a compound CRS (e.g. EPSG:32632+5773, UTM 32N + EGM96 height)
// has its heights converted to ellipsoidal heights through its geoid model;
// a CRS without a vertical part takes heights as ellipsoidal (the
// ellipsoid of its own datum), and says it assumed so. `--vertical-crs`
// replaces or supplies the vertical part.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"

namespace landmesh {

// What the user said about the DSM's CRS (command-line strings; empty:
// nothing said).
struct GeoOptions {
  // --crs: the DSM's CRS, replacing the one its file names (or supplying
  // one to a file that names none). Anything PROJ reads: "EPSG:2154",
  // "EPSG:2154+5720", WKT, PROJJSON. Must be projected (metres).
  std::string crs;
  // --vertical-crs: the vertical CRS of the heights ("EPSG:5773"), or
  // "ellipsoidal" (heights above the horizontal datum's ellipsoid).
  std::string verticalCrs;
};

// The resolved transformation and what it is, for report.json.
struct Georeference {
  std::string horizontal;      // e.g. "EPSG:32632 (WGS 84 / UTM zone 32N)"
  std::string vertical;        // e.g. "EPSG:5773 (EGM96 height)", or "ellipsoidal"
  std::string verticalSource;  // "crs" (the DSM's or --crs), "--vertical-crs", or "assumed"
  std::string operation;       // PROJ's name of the transformation used
  double accuracy = -1;        // its accuracy, metres, as PROJ's database states it (-1: unknown)
  std::vector<std::string> grids;  // the PROJ grids it uses (e.g. "us_nga_egm96_15.tif")
  // The transformation as a PROJ pipeline from (easting, northing, height)
  // in the DSM's CRS (GIS axis order, metres) to ECEF metres.
  std::string pipeline;
};

// Resolves the transformation for a DSM `path` whose file names the CRS
// `fileCrsWkt` (empty: none), under the user's `options`. kBadInput, one
// line:
//   - no CRS at all: "--dsm X: has no CRS; 3D Tiles need one
//     (gdal_edit.py -a_srs EPSG:N X, or --crs EPSG:N)";
//   - --crs or --vertical-crs that PROJ cannot read, or of the wrong kind
//     (a geographic --crs, a --vertical-crs that is not vertical), naming
//     the option and its value;
//   - a vertical datum whose geoid grid PROJ does not have: naming the grid
//     and how to get it (projsync --file NAME, or a folder in PROJ_DATA);
//   - a transformation that cannot place the DSM's centre.
// `west`, `south`, `east`, `north`: the DSM's extent in its CRS (metres),
// which narrows the choice among transformations to those valid there.
Status resolveGeoreference(const std::string& path, const std::string& fileCrsWkt, const GeoOptions& options,
                           double west, double south, double east, double north, Georeference* out);

// Checks the syntax and kind of `options` alone (no DSM needed), with the
// same messages as resolveGeoreference: for the command line, before any
// work.
Status checkGeoOptions(const GeoOptions& options);

// ECEF (metres) of `count` points given as (easting, northing, height) in
// the DSM's CRS, through geo.pipeline: enh[i] -> ecef[i] (the arrays must
// not overlap). Safe from several threads at once. kRuntime when PROJ fails on a
// point (outside the transformation's domain: the message gives the point).
Status projectToEcef(const Georeference& geo, const Vec3* enh, std::size_t count, Vec3* ecef);

}  // namespace landmesh
