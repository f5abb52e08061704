#include "landmesh/pipeline/run_config.hpp"

#include <algorithm>

#include <sstream>

namespace landmesh {

Status parseFormats(const std::string& list, OutputFormats* out) {
  OutputFormats f;
  f.vrml = f.obj = f.glb = f.tiles3d = false;
  std::stringstream in(list);
  std::string item;
  int count = 0;
  while (std::getline(in, item, ',')) {
    if (item == "vrml") f.vrml = true;
    else if (item == "obj") f.obj = true;
    else if (item == "glb") f.glb = true;
    else if (item == "3dtiles") f.glb = f.tiles3d = true;
    else
      return Status::badInput("--formats: unknown format '" + item + "' (available: vrml, obj, glb, 3dtiles)");
    ++count;
  }
  if (count == 0) return Status::badInput("--formats: empty list (available: vrml, obj, glb, 3dtiles)");
  *out = f;
  return Status::ok();
}

std::vector<std::string> formatNames(const OutputFormats& f) {
  std::vector<std::string> names;
  if (f.vrml) names.push_back("vrml");
  if (f.obj) names.push_back("obj");
  if (f.glb) names.push_back("glb");
  if (f.tiles3d) names.push_back("3dtiles");
  return names;
}

Status parseGlbCompression(const std::string& list, GlbOptions* out) {
  GlbOptions o;
  if (list == "none") {
    *out = o;
    return Status::ok();
  }
  std::string item;
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    item = list.substr(start, comma - start);
    start = comma + 1;
    if (item == "quantize") o.quantize = true;
    else if (item == "meshopt") o.meshopt = true;
    else
      return Status::badInput("--glb-compression: unknown entry '" + item +
                              "' (available: none, quantize, meshopt, quantize,meshopt)");
  }
  if (o.meshopt && !glbMeshoptAvailable())
    return Status::badInput("--glb-compression: meshopt needs a landmesh built with meshoptimizer (libmeshoptimizer-dev)");
  *out = o;
  return Status::ok();
}

std::string glbCompressionName(const GlbOptions& o) {
  if (o.quantize && o.meshopt) return "quantize,meshopt";
  if (o.quantize) return "quantize";
  if (o.meshopt) return "meshopt";
  return "none";
}

Status parseSimplifyMethod(const std::string& name, SimplifyMethod* out) {
  if (name == "qem") *out = SimplifyMethod::kImproved;
  else if (name == "greedy") *out = SimplifyMethod::kGreedy;
  else if (name == "paper") *out = SimplifyMethod::kPaper;
  else return Status::badInput("--simplify-method: unknown method '" + name + "' (available: qem, greedy, paper)");
  return Status::ok();
}

std::string simplifyMethodName(SimplifyMethod method) {
  switch (method) {
    case SimplifyMethod::kGreedy: return "greedy";
    case SimplifyMethod::kPaper: return "paper";
    case SimplifyMethod::kPlainHeap: return "plain-heap";
    default: return "qem";
  }
}

}  // namespace landmesh
