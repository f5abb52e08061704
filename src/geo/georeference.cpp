// PROJ adapter: the DSM's CRS to ECEF WGS 84. See
// include/landmesh/geo/georeference.hpp for the contract.
//
// The transformation is chosen here rather than by proj_create_crs_to_crs,
// which silently falls back to a "ballpark" vertical transformation (the
// geoid ignored: tens of metres) when the geoid grid is missing. Among the
// operations PROJ's database lists for the DSM's extent, best first, the
// first that PROJ can instantiate with the installed grids and that, for a
// vertical datum, applies a real height correction is used; when none
// does, the grids the best such operation lacks are named.
#include "landmesh/geo/georeference.hpp"

#include <proj.h>
#include <proj_experimental.h>  // proj_create_compound_crs, proj_crs_promote_to_3D

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace landmesh {
namespace {

struct ContextDeleter {
  void operator()(PJ_CONTEXT* c) const { proj_context_destroy(c); }
};
struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
struct ListDeleter {
  void operator()(PJ_OBJ_LIST* l) const { proj_list_destroy(l); }
};
using ContextPtr = std::unique_ptr<PJ_CONTEXT, ContextDeleter>;
using PjPtr = std::unique_ptr<PJ, PjDeleter>;
using ListPtr = std::unique_ptr<PJ_OBJ_LIST, ListDeleter>;

// A context that keeps PROJ's own messages off stderr (they come back as
// Status messages) and otherwise follows the user's environment
// (PROJ_DATA, PROJ_NETWORK).
ContextPtr quietContext() {
  ContextPtr ctx(proj_context_create());
  proj_log_level(ctx.get(), PJ_LOG_NONE);
  return ctx;
}

std::string str(const char* s) { return s ? s : ""; }

// "EPSG:5773 (EGM96 height)", or the name alone when the object has no id.
std::string displayName(PJ_CONTEXT* ctx, const PJ* obj) {
  (void)ctx;
  const std::string auth = str(proj_get_id_auth_name(obj, 0)), code = str(proj_get_id_code(obj, 0));
  const std::string name = str(proj_get_name(obj));
  if (auth.empty() || code.empty()) return name.empty() ? "unnamed CRS" : name;
  return auth + ":" + code + (name.empty() ? "" : " (" + name + ")");
}

// The CRS itself, or the source of a BoundCRS (a CRS with TOWGS84).
PjPtr unbound(PJ_CONTEXT* ctx, PjPtr crs) {
  if (crs && proj_get_type(crs.get()) == PJ_TYPE_BOUND_CRS) return PjPtr(proj_get_source_crs(ctx, crs.get()));
  return crs;
}

bool isProjected(PJ_TYPE t) { return t == PJ_TYPE_PROJECTED_CRS; }

bool isCrs(PJ_TYPE t) {
  switch (t) {
    case PJ_TYPE_CRS:
    case PJ_TYPE_GEODETIC_CRS:
    case PJ_TYPE_GEOCENTRIC_CRS:
    case PJ_TYPE_GEOGRAPHIC_CRS:
    case PJ_TYPE_GEOGRAPHIC_2D_CRS:
    case PJ_TYPE_GEOGRAPHIC_3D_CRS:
    case PJ_TYPE_VERTICAL_CRS:
    case PJ_TYPE_PROJECTED_CRS:
    case PJ_TYPE_COMPOUND_CRS:
    case PJ_TYPE_TEMPORAL_CRS:
    case PJ_TYPE_ENGINEERING_CRS:
    case PJ_TYPE_BOUND_CRS:
    case PJ_TYPE_OTHER_CRS:
      return true;
    default:
      return false;
  }
}

const char* kCrsExamples = "e.g. EPSG:2154, or EPSG:32632+5773 with its vertical CRS";
const char* kVerticalExamples =
    "e.g. EPSG:5773 (EGM96 height), EPSG:5720 (NGF-IGN69), EPSG:5709 (NAP), or ellipsoidal";

// The horizontal and vertical parts the user's options and the file's CRS
// make, as PROJ objects.
struct SourceCrs {
  PjPtr horizontal;  // projected
  PjPtr vertical;    // null: heights are ellipsoidal
  std::string verticalSource;
};

Status parseCrsOption(PJ_CONTEXT* ctx, const std::string& value, PjPtr* out) {
  PjPtr crs(proj_create(ctx, value.c_str()));
  if (!crs || !isCrs(proj_get_type(crs.get())))
    return Status::badInput("--crs " + value + ": not a CRS PROJ knows (" + kCrsExamples + ")");
  *out = std::move(crs);
  return Status::ok();
}

Status parseVerticalOption(PJ_CONTEXT* ctx, const std::string& value, PjPtr* out) {
  PjPtr crs(proj_create(ctx, value.c_str()));
  if (!crs) return Status::badInput("--vertical-crs " + value + ": not a CRS PROJ knows (" + kVerticalExamples + ")");
  crs = unbound(ctx, std::move(crs));
  if (!crs || proj_get_type(crs.get()) != PJ_TYPE_VERTICAL_CRS)
    return Status::badInput("--vertical-crs " + value + ": not a vertical CRS (" + kVerticalExamples + ")");
  *out = std::move(crs);
  return Status::ok();
}

// Splits `crs` (from --crs or the file, named `what` in messages) into
// its horizontal and vertical parts.
Status splitCrs(PJ_CONTEXT* ctx, PjPtr crs, const std::string& what, SourceCrs* out) {
  crs = unbound(ctx, std::move(crs));
  if (crs && proj_get_type(crs.get()) == PJ_TYPE_COMPOUND_CRS) {
    out->horizontal = unbound(ctx, PjPtr(proj_crs_get_sub_crs(ctx, crs.get(), 0)));
    out->vertical = unbound(ctx, PjPtr(proj_crs_get_sub_crs(ctx, crs.get(), 1)));
    if (!out->vertical || proj_get_type(out->vertical.get()) != PJ_TYPE_VERTICAL_CRS)
      return Status::badInput(what + ": its compound CRS has no vertical part PROJ understands");
    out->verticalSource = "crs";
  } else {
    out->horizontal = std::move(crs);
  }
  if (!out->horizontal || !isProjected(proj_get_type(out->horizontal.get())))
    return Status::badInput(what + ": " +
                            (out->horizontal ? displayName(ctx, out->horizontal.get()) : std::string("its CRS")) +
                            " is not a projected CRS in metres; 3D Tiles need one (" + kCrsExamples + ")");
  return Status::ok();
}

Status sourceCrs(PJ_CONTEXT* ctx, const std::string& path, const std::string& fileCrsWkt, const GeoOptions& options,
                 SourceCrs* out) {
  PjPtr crs;
  std::string what;
  if (!options.crs.empty()) {
    LANDMESH_RETURN_IF_ERROR(parseCrsOption(ctx, options.crs, &crs));
    what = "--crs " + options.crs;
  } else if (!fileCrsWkt.empty()) {
    crs.reset(proj_create(ctx, fileCrsWkt.c_str()));
    if (!crs) return Status::badInput("--dsm " + path + ": PROJ cannot read its CRS (set one with --crs EPSG:N)");
    what = "--dsm " + path;
  } else {
    return Status::badInput("--dsm " + path + ": has no CRS; 3D Tiles need one (gdal_edit.py -a_srs EPSG:N " + path +
                            ", or --crs EPSG:N)");
  }
  LANDMESH_RETURN_IF_ERROR(splitCrs(ctx, std::move(crs), what, out));
  if (options.verticalCrs == "ellipsoidal") {
    out->vertical.reset();
    out->verticalSource = "--vertical-crs";
  } else if (!options.verticalCrs.empty()) {
    LANDMESH_RETURN_IF_ERROR(parseVerticalOption(ctx, options.verticalCrs, &out->vertical));
    out->verticalSource = "--vertical-crs";
  } else if (!out->vertical) {
    out->verticalSource = "assumed";
  }
  return Status::ok();
}

// The operation's grids: (short name, installed).
std::vector<std::pair<std::string, bool>> gridsOf(PJ_CONTEXT* ctx, PJ* op) {
  std::vector<std::pair<std::string, bool>> grids;
  const int n = proj_coordoperation_get_grid_used_count(ctx, op);
  for (int i = 0; i < n; ++i) {
    const char *shortName = nullptr, *fullName = nullptr, *package = nullptr, *url = nullptr;
    int direct = 0, open = 0, available = 0;
    if (proj_coordoperation_get_grid_used(ctx, op, i, &shortName, &fullName, &package, &url, &direct, &open,
                                          &available))
      grids.emplace_back(str(shortName), available != 0);
  }
  return grids;
}

// Whether `op` leaves heights as they are where it should convert them
// (PROJ names such steps "ballpark vertical transformation").
bool ignoresVerticalDatum(PJ* op) {
  return str(proj_get_name(op)).find("ballpark vertical") != std::string::npos;
}

// The DSM's extent in degrees (west, south, east, north) through the
// horizontal CRS, to narrow the transformations to those valid there.
bool extentInDegrees(PJ_CONTEXT* ctx, PJ* horizontal, const double xy[4], double lonlat[4]) {
  PjPtr geographic(proj_crs_get_geodetic_crs(ctx, horizontal));
  if (!geographic) return false;
  PjPtr op(proj_create_crs_to_crs_from_pj(ctx, horizontal, geographic.get(), nullptr, nullptr));
  if (!op) return false;
  PjPtr gis(proj_normalize_for_visualization(ctx, op.get()));
  if (!gis) return false;
  lonlat[0] = lonlat[1] = INFINITY;
  lonlat[2] = lonlat[3] = -INFINITY;
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 2; ++j) {
      PJ_COORD c = proj_coord(xy[0] + (xy[2] - xy[0]) * i / 2, xy[1] + (xy[3] - xy[1]) * j / 2, 0, 0);
      c = proj_trans(gis.get(), PJ_FWD, c);
      if (!std::isfinite(c.xy.x) || !std::isfinite(c.xy.y)) return false;
      lonlat[0] = std::min(lonlat[0], c.xy.x), lonlat[2] = std::max(lonlat[2], c.xy.x);
      lonlat[1] = std::min(lonlat[1], c.xy.y), lonlat[3] = std::max(lonlat[3], c.xy.y);
    }
  return true;
}

std::string missingGridMessage(const std::string& who, const std::string& vertical,
                               const std::vector<std::string>& missing) {
  std::string names;
  for (const std::string& g : missing) names += (names.empty() ? "" : ", ") + g;
  const std::string first = missing.front();
  return who + ": its heights (" + vertical + ") need PROJ's grid " + names + ", which is not installed (get it with " +
         "projsync --file " + first + ", or put it in a folder listed in PROJ_DATA)";
}

}  // namespace

Status checkGeoOptions(const GeoOptions& options) {
  ContextPtr ctx = quietContext();
  if (!options.crs.empty()) {
    PjPtr crs;
    LANDMESH_RETURN_IF_ERROR(parseCrsOption(ctx.get(), options.crs, &crs));
    SourceCrs parts;
    LANDMESH_RETURN_IF_ERROR(splitCrs(ctx.get(), std::move(crs), "--crs " + options.crs, &parts));
  }
  if (!options.verticalCrs.empty() && options.verticalCrs != "ellipsoidal") {
    PjPtr vertical;
    LANDMESH_RETURN_IF_ERROR(parseVerticalOption(ctx.get(), options.verticalCrs, &vertical));
  }
  return Status::ok();
}

Status resolveGeoreference(const std::string& path, const std::string& fileCrsWkt, const GeoOptions& options,
                           double west, double south, double east, double north, Georeference* out) {
  ContextPtr holder = quietContext();
  PJ_CONTEXT* ctx = holder.get();
  SourceCrs parts;
  LANDMESH_RETURN_IF_ERROR(sourceCrs(ctx, path, fileCrsWkt, options, &parts));
  const std::string who = parts.verticalSource == "--vertical-crs" ? "--vertical-crs " + options.verticalCrs
                          : !options.crs.empty()                   ? "--crs " + options.crs
                                                                   : "--dsm " + path;
  Georeference g;
  g.horizontal = displayName(ctx, parts.horizontal.get());
  g.vertical = parts.vertical ? displayName(ctx, parts.vertical.get()) : "ellipsoidal";
  g.verticalSource = parts.verticalSource;

  // Source: the horizontal CRS with its vertical one, or made 3D (heights
  // above its ellipsoid). Target: ECEF WGS 84.
  PjPtr source(parts.vertical ? proj_create_compound_crs(ctx, proj_get_name(parts.horizontal.get()),
                                                         parts.horizontal.get(), parts.vertical.get())
                              : proj_crs_promote_to_3D(ctx, nullptr, parts.horizontal.get()));
  PjPtr target(proj_create(ctx, "EPSG:4978"));
  if (!source || !target) return Status::badInput(who + ": PROJ cannot make a 3D CRS of it");

  std::unique_ptr<PJ_OPERATION_FACTORY_CONTEXT, void (*)(PJ_OPERATION_FACTORY_CONTEXT*)> factory(
      proj_create_operation_factory_context(ctx, nullptr), proj_operation_factory_context_destroy);
  proj_operation_factory_context_set_grid_availability_use(ctx, factory.get(), PROJ_GRID_AVAILABILITY_IGNORED);
  proj_operation_factory_context_set_spatial_criterion(ctx, factory.get(), PROJ_SPATIAL_CRITERION_PARTIAL_INTERSECTION);
  const double xy[4] = {west, south, east, north};
  double lonlat[4];
  if (extentInDegrees(ctx, parts.horizontal.get(), xy, lonlat))
    proj_operation_factory_context_set_area_of_interest(ctx, factory.get(), lonlat[0], lonlat[1], lonlat[2], lonlat[3]);
  ListPtr ops(proj_create_operations(ctx, source.get(), target.get(), factory.get()));
  const int count = ops ? proj_list_get_count(ops.get()) : 0;

  PjPtr chosen;
  std::vector<std::string> lacking;  // the missing grids of the best operation that would do
  for (int i = 0; i < count && !chosen; ++i) {
    PjPtr op(proj_list_get(ctx, ops.get(), i));
    if (!op || (parts.vertical && ignoresVerticalDatum(op.get()))) continue;
    std::vector<std::string> missing;
    for (const auto& [name, installed] : gridsOf(ctx, op.get()))
      if (!installed) missing.push_back(name);
    if (missing.empty() && proj_coordoperation_is_instantiable(ctx, op.get())) {
      chosen = std::move(op);
    } else if (!missing.empty() && (lacking.empty() || missing.size() < lacking.size())) {
      lacking = missing;
    }
  }
  if (!chosen) {
    if (!lacking.empty()) return Status::badInput(missingGridMessage(who, g.vertical, lacking));
    return Status::badInput(who + ": PROJ knows no transformation from " + g.horizontal + " with heights " +
                            g.vertical + " to WGS 84");
  }
  g.operation = str(proj_get_name(chosen.get()));
  g.accuracy = proj_coordoperation_get_accuracy(ctx, chosen.get());
  for (const auto& grid : gridsOf(ctx, chosen.get())) g.grids.push_back(grid.first);
  // GIS axis order (easting first, whatever the CRS's own order).
  PjPtr gis(proj_normalize_for_visualization(ctx, chosen.get()));
  if (!gis) return Status::badInput(who + ": PROJ cannot order the axes of " + g.operation);
  g.pipeline = str(proj_as_proj_string(ctx, gis.get(), PJ_PROJ_5, nullptr));
  if (g.pipeline.empty()) g.pipeline = str(proj_as_projjson(ctx, gis.get(), nullptr));
  if (g.pipeline.empty()) return Status::badInput(who + ": PROJ cannot write out " + g.operation);

  // The DSM's centre must land somewhere.
  const Vec3 centre{(west + east) / 2, (south + north) / 2, 0};
  Vec3 placed;
  Status s = projectToEcef(g, &centre, 1, &placed);
  if (!s.isOk()) return Status::badInput("--dsm " + path + ": " + s.message());
  *out = std::move(g);
  return Status::ok();
}

namespace {

// One PROJ context and transformation per thread (PROJ objects are not
// thread safe), made again when another pipeline is asked for.
struct ThreadProjector {
  std::string pipeline;
  ContextPtr ctx;
  PjPtr op;
};

}  // namespace

Status projectToEcef(const Georeference& geo, const Vec3* enh, std::size_t count, Vec3* ecef) {
  thread_local ThreadProjector t;
  if (!t.op || t.pipeline != geo.pipeline) {
    t.op.reset();
    t.ctx = quietContext();
    t.op.reset(proj_create(t.ctx.get(), geo.pipeline.c_str()));
    t.pipeline = geo.pipeline;
    if (!t.op) return Status::runtime("PROJ cannot instantiate " + geo.operation);
  }
  std::copy(enh, enh + count, ecef);
  if (count == 0) return Status::ok();
  double* base = &ecef[0].x;
  const std::size_t stride = sizeof(Vec3);
  proj_errno_reset(t.op.get());
  proj_trans_generic(t.op.get(), PJ_FWD, base, stride, count, base + 1, stride, count, base + 2, stride, count,
                     nullptr, 0, 0);
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(ecef[i].x) || !std::isfinite(ecef[i].y) || !std::isfinite(ecef[i].z)) {
      char where[160];
      std::snprintf(where, sizeof where, "PROJ cannot place the point E %.3f N %.3f H %.3f (%s)", enh[i].x, enh[i].y,
                    enh[i].z, geo.operation.c_str());
      return Status::runtime(where);
    }
  }
  return Status::ok();
}

}  // namespace landmesh
