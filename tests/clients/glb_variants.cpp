// Writes the optional glb variants of a finished run's tiles, so the client
// tests can open them too: `landmesh run` writes plain glb only.
// Usage: landmesh_glb_variants OUTDIR
// Reads every OUTDIR/tiles/R_C.obj (+ R_C.jpg when its .mtl names one) and
// writes OUTDIR/variants/R_C.quantized.glb (KHR_mesh_quantization),
// R_C.meshopt.glb (EXT_meshopt_compression over float data) and
// R_C.quantized-meshopt.glb (both), the latter two only when this build has
// meshoptimizer. Exit 0 done, 1 an unreadable tile (named), 2 bad usage.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "landmesh/io/gltf_writer.hpp"

namespace fs = std::filesystem;
using namespace landmesh;

namespace {

bool readFile(const fs::path& p, std::string* out) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return false;
  std::stringstream s;
  s << f.rdbuf();
  *out = s.str();
  return true;
}

// Parses landmesh's own OBJ (v, vt, f a/a b/b c/c, "# origin x y z").
bool parseObj(const std::string& text, TileMesh* mesh, std::vector<Uv>* uv, TileText* tile) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string tag;
    if (!(l >> tag)) continue;  // empty line
    if (tag == "v") {
      Vec3 p;
      l >> p.x >> p.y >> p.z;
      mesh->positions.push_back(p);
    } else if (tag == "vt") {
      Uv t;
      l >> t.u >> t.v;
      uv->push_back(t);
    } else if (tag == "f") {
      Tri t;
      for (uint32_t& v : t.v) {
        std::string corner;
        l >> corner;
        v = static_cast<uint32_t>(std::stoul(corner.substr(0, corner.find('/')))) - 1;
        if (v >= mesh->positions.size()) return false;
      }
      mesh->triangles.push_back(t);
    } else if (tag == "#") {
      std::string word;
      l >> word;
      if (word == "origin") l >> tile->origin[0] >> tile->origin[1] >> tile->origin[2];
    }
    if (l.fail()) return false;
  }
  return uv->empty() || uv->size() == mesh->positions.size();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: landmesh_glb_variants OUTDIR\n";
    return 2;
  }
  const fs::path out = argv[1];
  std::error_code ec;
  fs::create_directories(out / "variants", ec);
  if (ec) {
    std::cerr << "landmesh_glb_variants: cannot create " << (out / "variants") << ": " << ec.message() << "\n";
    return 1;
  }
  struct Variant {
    const char* suffix;
    GlbOptions options;
  };
  std::vector<Variant> variants = {{".quantized.glb", {true, false}}};
  if (glbMeshoptAvailable()) {
    variants.push_back({".meshopt.glb", {false, true}});
    variants.push_back({".quantized-meshopt.glb", {true, true}});
  }
  int tiles = 0;
  for (const auto& entry : fs::directory_iterator(out / "tiles", ec)) {
    if (entry.path().extension() != ".obj") continue;
    const std::string name = entry.path().stem().string();
    std::string text, mtl, jpegText;
    TileMesh mesh;
    std::vector<Uv> uv;
    TileText tile;
    tile.name = name;
    if (!readFile(entry.path(), &text) || !parseObj(text, &mesh, &uv, &tile)) {
      std::cerr << "landmesh_glb_variants: cannot read tile " << entry.path() << "\n";
      return 1;
    }
    std::vector<uint8_t> jpeg;
    if (readFile(out / "tiles" / (name + ".mtl"), &mtl) && mtl.find("map_Kd") != std::string::npos) {
      if (!readFile(out / "tiles" / (name + ".jpg"), &jpegText)) {
        std::cerr << "landmesh_glb_variants: " << name << ".mtl names a texture, " << name << ".jpg is unreadable\n";
        return 1;
      }
      jpeg.assign(jpegText.begin(), jpegText.end());
      tile.textureFile = name + ".jpg";
    }
    for (const Variant& v : variants) {
      const std::string glb = formatGlb(mesh, uv, &jpeg, tile, v.options);
      std::ofstream f(out / "variants" / (name + v.suffix), std::ios::binary);
      f.write(glb.data(), static_cast<std::streamsize>(glb.size()));
      if (!f) {
        std::cerr << "landmesh_glb_variants: cannot write " << (out / "variants" / (name + v.suffix)) << "\n";
        return 1;
      }
    }
    ++tiles;
  }
  if (ec || tiles == 0) {
    std::cerr << "landmesh_glb_variants: no tiles/*.obj in " << out << (ec ? ": " + ec.message() : "") << "\n";
    return 1;
  }
  std::cout << "landmesh_glb_variants: " << tiles << " tiles x " << variants.size() << " variants in "
            << (out / "variants") << (glbMeshoptAvailable() ? "" : " (no meshoptimizer: meshopt variants not written)")
            << "\n";
  return 0;
}
