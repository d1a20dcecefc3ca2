#pragma once
// A small software rasteriser for the report's still pictures: a pinhole camera, a z-buffer, and
// Lambert shading of flat triangles under one light from over the camera's shoulder. Enough to
// show the cell, the robot's collision shapes and the object in perspective without a GPU (the
// report is written on machines that have none), fast enough for a dozen pictures a run.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "geometry/image.h"
#include "geometry/pose.h"
#include "geometry/shape.h"

namespace cellplan::app {

// A camera at `eye` looking at `target`, world z up in the picture (the eye must not be straight
// above or below the target). Pixels are square; fov_y_deg spans the picture's height.
struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d(2, 0, 1);
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double fov_y_deg = 35.0;
  int width = 900;
  int height = 600;
};

// The camera that looks at the box's centre from `direction` (from the box towards the eye), as
// near as it can with the whole box in the picture.
Camera cameraOnto(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& direction, int width, int height,
                  double fov_y_deg = 35.0);

class ShadedView {
 public:
  ShadedView(const Camera& camera, geometry::Rgb background);

  // The mesh's triangles at T_world_mesh in `colour` shaded by how squarely they face the light
  // (either side: meshes from files are not all wound alike), hidden behind what is nearer. An
  // opacity below 1 draws a translucent layer: in each pixel the mesh's nearest face turned to
  // the camera (wound as TriangleMesh says), if nothing drawn is nearer, blended over the picture
  // once, the depth left as it was. Draw translucent meshes after the opaque ones.
  void drawMesh(const geometry::TriangleMesh& mesh, const geometry::Pose& T_world_mesh, geometry::Rgb colour,
                double opacity = 1.0);
  // A line `width` pixels wide, unshaded, hidden where something is nearer.
  void drawLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b, geometry::Rgb colour, double width);

  // Where a world point appears (pixel column, row) and its depth along the view, or nothing
  // when it is behind the camera's near plane.
  std::optional<Eigen::Vector3d> project(const Eigen::Vector3d& p_world) const;
  const geometry::Image<geometry::Rgb>& image() const { return image_; }

 private:
  // Calls plot(pixel index, 1 / depth, lit colour) for every pixel centre in the triangle.
  template <class Plot>
  void fillTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, geometry::Rgb colour,
                    bool front_only, Plot&& plot);

  Camera camera_;
  Eigen::Matrix3d R_camera_world_;  // rows: right, down, forward
  double focal_px_;
  Eigen::Vector3d light_world_;  // unit, towards the light
  geometry::Image<geometry::Rgb> image_;
  std::vector<float> depth_;        // per pixel, 1 / depth along the view; 0 where nothing is drawn
  std::vector<float> layer_depth_;  // a translucent mesh's, while it is drawn
  std::vector<geometry::Rgb> layer_colour_;
};

}  // namespace cellplan::app
