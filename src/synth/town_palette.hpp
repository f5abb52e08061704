// Orthophoto colours of the synthetic town (private to src/synth).
#pragma once

#include <cstdint>

#include "town_scene.hpp"

namespace landmesh::synth {

// Writes the R, G, B of `s`, seen at x east, y north (metres), into rgb[0..2].
// Roof planes and crowns are shaded by their slope and aspect (sun from the
// north-west, 45 degrees high) so that the planes of a roof differ.
void townColour(const TownScene& scene, const TownSample& s, double x, double y, uint64_t pixelHash,
                TownScene::Memo& memo, uint8_t* rgb);

}  // namespace landmesh::synth
