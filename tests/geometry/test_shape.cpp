// The primitives as triangle meshes (what the recorder renders the robot's links with): closed,
// wound outward, and as big as the primitive within the facets' chord error.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/mesh_properties.h"
#include "geometry/shape.h"

namespace cellplan::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

struct Expected {
  ShapeGeometry shape;
  double volume;
  Eigen::Vector3d half_extent;  // of the axis-aligned bounding box
};

class Triangulated : public ::testing::TestWithParam<int> {};

TEST_P(Triangulated, IsClosedOutwardAndHasThePrimitivesVolume) {
  const double r = 0.04, l = 0.13;
  const std::vector<Expected> shapes{
      {Box{{0.26, 0.22, 0.24}}, 0.26 * 0.22 * 0.24, {0.13, 0.11, 0.12}},
      {Sphere{r}, 4.0 / 3.0 * kPi * r * r * r, {r, r, r}},
      {Cylinder{r, l}, kPi * r * r * l, {r, r, l / 2}},
      {Capsule{r, l}, kPi * r * r * l + 4.0 / 3.0 * kPi * r * r * r, {r, r, l / 2 + r}},
  };
  const int segments = GetParam();
  // An inscribed polygon of n sides has the area n/(2 pi) sin(2 pi/n) of its circle's; a solid
  // of revolution loses about that share of its volume twice over (around and along a sphere's
  // meridian), so 3 times it bounds the shortfall.
  const double shortfall = 3.0 * (1.0 - segments / (2 * kPi) * std::sin(2 * kPi / segments));
  for (const Expected& e : shapes) {
    const TriangleMesh mesh = triangulated(e.shape, segments);
    const MeshCheck check = checkMesh(mesh);
    EXPECT_TRUE(check.closed()) << describe(e.shape) << ": " << check.boundary_edges << " boundary, "
                                << check.misoriented_edges << " misoriented edges";
    EXPECT_EQ(check.degenerate_triangles, 0u) << describe(e.shape);
    const double volume = massProperties(mesh, 1.0).volume;         // negative if wound inward
    EXPECT_LE(volume, e.volume * (1 + 1e-9)) << describe(e.shape);  // vertices on the surface: inscribed
    EXPECT_GE(volume, e.volume * (1 - shortfall)) << describe(e.shape) << " with " << segments << " segments";
    Eigen::AlignedBox3d box;
    for (const auto& v : mesh.vertices) box.extend(v);
    EXPECT_TRUE(box.max().isApprox(e.half_extent, 1e-9)) << describe(e.shape) << ": " << box.max().transpose();
    EXPECT_TRUE(box.min().isApprox(-e.half_extent, 1e-9)) << describe(e.shape) << ": " << box.min().transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Segments, Triangulated, ::testing::Values(8, 12, 32));

TEST(Triangulated, AMeshIsItself) {
  auto mesh = std::make_shared<TriangleMesh>(triangulated(Box{{1, 2, 3}}));
  const TriangleMesh same = triangulated(Mesh{mesh, true});
  EXPECT_EQ(same.vertices, mesh->vertices);
  EXPECT_EQ(same.triangles, mesh->triangles);
}

}  // namespace
}  // namespace cellplan::geometry
