#pragma once
// The images the recorder passes between its stages: row-major, pixel (u, v) = (column, row).

#include "geometry/image.h"

namespace cellplan::recorder {

using geometry::Image;
using geometry::Rgb;

using DepthImage = Image<double>;  // z along the optical axis in metres; 0 = no reading
using ColourImage = Image<Rgb>;

constexpr int kNoSurface = -1;

// What an ideal pinhole camera sees through each pixel's centre: the input of the sensor model
// and of the shading.
struct TrueView {
  DepthImage depth;             // 0 where the ray hits nothing
  Image<double> cos_incidence;  // |cos| of the angle between the ray and the surface's normal
  Image<int> surface;           // index of the surface hit, kNoSurface where none
};

}  // namespace cellplan::recorder
