// The report's software rasteriser against known answers: the pinhole projection, the z-buffer,
// the shading, and a camera fitted to a box.
#include <gtest/gtest.h>

#include <set>

#include "shaded_view.h"

namespace cellplan::app {
namespace {

using geometry::Rgb;
constexpr Rgb kWhite{255, 255, 255};

// A square facing +x (towards a camera on the x axis), centred at c, side s.
geometry::TriangleMesh squareFacingX(const Eigen::Vector3d& c, double s) {
  geometry::TriangleMesh m;
  const double h = 0.5 * s;
  m.vertices = {c + Eigen::Vector3d(0, -h, -h), c + Eigen::Vector3d(0, h, -h), c + Eigen::Vector3d(0, h, h),
                c + Eigen::Vector3d(0, -h, h)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Camera onXAxis() {
  Camera camera;
  camera.eye = {2, 0, 0};
  camera.target = {0, 0, 0};
  camera.fov_y_deg = 90;  // focal length = half the height: 100 px
  camera.width = camera.height = 200;
  return camera;
}

TEST(ShadedView, ProjectsAsAPinholeWithZUpAndTheCamerasRightToTheRight) {
  const ShadedView view(onXAxis(), kWhite);
  // Looking along -x with z up, the camera's right is +y: (0, 0.5, 0.5) is 2 m ahead, 0.5 m right
  // and up, at 100 px focal length 25 px right of and above the centre.
  const auto p = view.project({0, 0.5, 0.5});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 125.0, 1e-9);
  EXPECT_NEAR(p->y(), 75.0, 1e-9);
  EXPECT_NEAR(p->z(), 2.0, 1e-12);
  EXPECT_FALSE(view.project({3, 0, 0}).has_value()) << "behind the camera";
  Camera straight_down = onXAxis();
  straight_down.eye = {0, 0, 2};
  EXPECT_THROW(ShadedView(straight_down, kWhite), std::invalid_argument) << "no up in the picture";
}

TEST(ShadedView, TheNearerSurfaceHidesTheFartherWhateverTheOrderDrawn) {
  for (bool near_first : {true, false}) {
    ShadedView view(onXAxis(), kWhite);
    const auto near = squareFacingX({0.5, 0, 0}, 0.4), far = squareFacingX({-0.5, 0, 0}, 2.0);
    const Rgb red{200, 0, 0}, blue{0, 0, 200};
    if (near_first)
      view.drawMesh(near, geometry::Pose::Identity(), red), view.drawMesh(far, geometry::Pose::Identity(), blue);
    else
      view.drawMesh(far, geometry::Pose::Identity(), blue), view.drawMesh(near, geometry::Pose::Identity(), red);
    const Rgb centre = view.image().at(100, 100), edge = view.image().at(100, 40);
    EXPECT_GT(centre.r, 0) << "the near square is in front (drawn first: " << near_first << ")";
    EXPECT_EQ(centre.b, 0);
    EXPECT_GT(edge.b, 0) << "the far square shows around it";
    EXPECT_EQ(view.image().at(2, 2), kWhite) << "the far square (2 m wide at 2.5 m) leaves the corners";
  }
}

TEST(ShadedView, FlatFacesAreOneShadeAndCurvedOnesMany) {
  ShadedView view(onXAxis(), kWhite);
  view.drawMesh(squareFacingX({0, 0, 0.5}, 0.4), geometry::Pose::Identity(), {200, 200, 200});
  const geometry::TriangleMesh ball = geometry::triangulated(geometry::Sphere{0.3}, 32);
  view.drawMesh(ball, geometry::Pose(Eigen::Translation3d(0, 0, -0.4)), {200, 200, 200});
  std::set<int> square, sphere;
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 200; ++u) {
      const Rgb p = view.image().at(u, v);
      if (p == kWhite) continue;
      (v < 100 ? square : sphere).insert(p.r);
    }
  EXPECT_EQ(square.size(), 1u) << "a flat face is lit alike all over";
  EXPECT_LT(*square.begin(), 200) << "and not brighter than its colour";
  EXPECT_GT(sphere.size(), 20u) << "a sphere's facets turn from the light by degrees";
}

TEST(ShadedView, TranslucentMeshesBlendOverWhatIsDrawnAndHideNothing) {
  ShadedView view(onXAxis(), kWhite);
  view.drawMesh(squareFacingX({-0.5, 0, 0}, 0.4), geometry::Pose::Identity(), {0, 200, 0});
  const Rgb green = view.image().at(100, 100);
  // A closed box: the pixel looks through two of its faces, and is blended once.
  geometry::TriangleMesh haze;
  geometry::appendBox(haze, Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, -0.5, -0.5), Eigen::Vector3d(0.1, 0.5, 0.5)));
  view.drawMesh(haze, geometry::Pose::Identity(), {0, 0, 0}, 0.25);
  const Rgb hazed = view.image().at(100, 100), white_hazed = view.image().at(100, 80);
  EXPECT_NEAR(hazed.g, 0.75 * green.g, 1.0) << "a quarter of black over the green square behind";
  EXPECT_NEAR(white_hazed.r, 0.75 * 255, 1.0) << "and over the white background";
  // The haze wrote no depth: an opaque square behind it, drawn after it, is drawn.
  view.drawMesh(squareFacingX({-0.2, 0, 0}, 0.2), geometry::Pose::Identity(), {200, 0, 0});
  EXPECT_GT(view.image().at(100, 100).r, 100);
}

TEST(CameraOnto, TheWholeBoxIsInThePictureAndFillsIt) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.3, -0.6, -0.2), Eigen::Vector3d(0.8, 0.6, 0.5));
  for (const Eigen::Vector3d& from :
       {Eigen::Vector3d(1.75, -0.75, 1.05), Eigen::Vector3d(-0.45, 0, 1), Eigen::Vector3d(0, 1, 0.2)}) {
    const Camera camera = cameraOnto(box, from, 900, 600);
    const ShadedView view(camera, kWhite);
    double margin = 1e9;  // the least distance of a corner from the picture's edge, in pixels
    for (int k = 0; k < 8; ++k) {
      const auto p = view.project(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
      ASSERT_TRUE(p.has_value());
      margin = std::min({margin, p->x(), camera.width - p->x(), p->y(), camera.height - p->y()});
    }
    EXPECT_GE(margin, 0.0) << "every corner in the picture, from " << from.transpose();
    // The fit leaves a 4 % margin of distance: a corner comes within a tenth of the picture's edge.
    EXPECT_LT(margin, 0.1 * camera.height) << "the box fills the picture, from " << from.transpose();
  }
}

}  // namespace
}  // namespace cellplan::app
