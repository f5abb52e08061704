#include "landmesh/io/tile_formats.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace landmesh {
namespace {

// Seam points of a cut needle fan can lie well under a micrometre apart:
// the text must keep them apart (9 decimals) so no triangle turns flat.
TEST(TileFormats, CoordinatesKeepSubMicrometreSpacing) {
  TileMesh m;
  m.positions = {{204.8, 138.9034341, 492.3193}, {204.8, 138.9034345, 492.3193}, {204.808509, 138.901913, 492.6532}};
  m.triangles = {{{0, 2, 1}}};
  TileText t;
  t.name = "1_2";
  const std::string obj = formatObj(m, {}, t);
  std::istringstream in(obj);
  std::string line, first, second;
  while (std::getline(in, line))
    if (line.rfind("v ", 0) == 0) (first.empty() ? first : second.empty() ? second : line) = line;
  EXPECT_NE(first, second) << obj;
  EXPECT_NE(obj.find("138.903434100"), std::string::npos) << obj;
  const std::string wrl = formatVrmlTile(m, {}, t);
  EXPECT_NE(wrl.find("-138.903434500"), std::string::npos) << wrl;
}

}  // namespace
}  // namespace landmesh
