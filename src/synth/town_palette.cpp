// Orthophoto colours: a base colour per material (per house or tree for roofs
// and crowns), Lambert shading of sloped surfaces, texture noise on grass and
// per-pixel grain on everything.
#include "town_palette.hpp"

#include <algorithm>
#include <cmath>


namespace landmesh::synth {
namespace {

struct Rgb {
  double r, g, b;
};

constexpr Rgb kTiledRoofs[] = {{168, 72, 52}, {140, 56, 44}, {118, 74, 52}, {186, 100, 64}, {74, 74, 80}, {112, 110, 106}};
constexpr Rgb kFlatRoofs[] = {{136, 134, 128}, {152, 146, 134}, {88, 88, 92}};
constexpr Rgb kBigRoofs[] = {{172, 172, 168}, {94, 94, 100}, {128, 138, 108}};
constexpr Rgb kStreet{72, 72, 76}, kLaneMark{222, 222, 216}, kPavement{150, 148, 143}, kYard{116, 114, 110};
constexpr Rgb kGrass{86, 126, 56}, kParkGrass{76, 130, 58}, kDryGrass{128, 132, 72};
constexpr Rgb kParapet{186, 184, 178}, kRoofUnit{196, 196, 194};

// Brightness factor of a surface with height gradient (gx, gy): 1 when flat.
double shading(double gx, double gy) {
  // Sun direction (-0.5, 0.5, sqrt(0.5)); surface normal (-gx, -gy, 1) / |.|.
  constexpr double kSunZ = 0.70710678118654752;
  const double lambert = (0.5 * gx - 0.5 * gy + kSunZ) / std::sqrt(gx * gx + gy * gy + 1.0);
  return 0.3 + (0.7 / kSunZ) * std::max(0.0, lambert);
}

// Uniform in [-1, 1] from 16 bits of the pixel hash.
double grain(uint64_t pixelHash) { return static_cast<double>((pixelHash >> 48) & 0xFFFF) * (1.0 / 32767.5) - 1.0; }

// A byte of the object's variant bits as a fraction in [0, 1].
double fraction(uint32_t variant, int byte) { return static_cast<double>((variant >> (8 * byte)) & 0xFF) * (1.0 / 255.0); }

// The same as a factor in [1 - spread, 1 + spread].
double variation(uint32_t variant, int byte, double spread) {
  return 1.0 + spread * (2.0 * fraction(variant, byte) - 1.0);
}

Rgb scaled(Rgb c, double f) { return {c.r * f, c.g * f, c.b * f}; }

// Rounded and clamped to 0..255 (min/max compile to branch-free instructions).
uint8_t toByte(double v) { return static_cast<uint8_t>(std::min(std::max(v, 0.0), 255.0) + 0.5); }

}  // namespace

void townColour(const TownScene& scene, const TownSample& s, double x, double y, uint64_t pixelHash,
                TownScene::Memo& memo, uint8_t* rgb) {
  const double n = grain(pixelHash);
  Rgb c{0, 0, 0};
  double noise = 0.0;  // grey levels of grain
  switch (s.material) {
    case Material::kStreet: c = kStreet, noise = 6; break;
    case Material::kLaneMark: c = kLaneMark, noise = 5; break;
    case Material::kPavement: c = kPavement, noise = 8; break;
    case Material::kYard: c = kYard, noise = 7; break;
    case Material::kGrass:
    case Material::kParkGrass: {
      const double fine = scene.lawnTexture(x, y, memo), dry = scene.lawnDryness(x, y, memo);
      const Rgb base = s.material == Material::kGrass ? kGrass : kParkGrass;
      c = {base.r + (kDryGrass.r - base.r) * dry, base.g + (kDryGrass.g - base.g) * dry,
           base.b + (kDryGrass.b - base.b) * dry};
      c = scaled(c, 1.0 + 0.14 * fine);
      noise = 10;
      break;
    }
    case Material::kFlatRoof: c = scaled(kFlatRoofs[s.variant % 3], variation(s.variant, 1, 0.06)), noise = 5; break;
    case Material::kBigRoof: c = scaled(kBigRoofs[s.variant % 3], variation(s.variant, 1, 0.05)), noise = 5; break;
    case Material::kParapet: c = kParapet, noise = 5; break;
    case Material::kRoofUnit: c = kRoofUnit, noise = 4; break;
    case Material::kGableRoof:
    case Material::kHipRoof:
      c = scaled(kTiledRoofs[s.variant % 6], variation(s.variant, 1, 0.08) * shading(s.slopeX, s.slopeY));
      noise = 5;
      break;
    case Material::kTree: {
      const Rgb base{40 + 20 * fraction(s.variant, 0), 68 + 28 * fraction(s.variant, 1), 30 + 16 * fraction(s.variant, 2)};
      c = scaled(base, shading(s.slopeX, s.slopeY) * (1.0 + 0.18 * n));
      noise = 0;
      break;
    }
  }
  rgb[0] = toByte(c.r + noise * n);
  rgb[1] = toByte(c.g + noise * n);
  rgb[2] = toByte(c.b + noise * n);
}

}  // namespace landmesh::synth
