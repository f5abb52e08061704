#include "landmesh/pipeline/run_config.hpp"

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

}  // namespace landmesh
