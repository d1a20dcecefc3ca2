#include "shaded_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cellplan::app {
namespace {

using geometry::Rgb;

constexpr double kNear = 0.01;       // m: what is nearer the eye than this is not drawn
constexpr double kAmbient = 0.35;    // the share of a colour a face turned away from the light keeps
constexpr double kLineLift = 1.002;  // lines win the depth test against the surface they lie on

// Rows: the camera's right, down and forward in the world.
Eigen::Matrix3d cameraAxes(const Camera& camera) {
  const Eigen::Vector3d forward = (camera.target - camera.eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (!(right.norm() > 1e-9))
    throw std::invalid_argument("a camera looks at its target from straight above or below: the picture has no up");
  Eigen::Matrix3d R;
  R.row(0) = right.normalized().transpose();
  R.row(1) = forward.cross(right.normalized()).transpose();
  R.row(2) = forward.transpose();
  return R;
}

double focalPixels(const Camera& camera) {
  return 0.5 * camera.height / std::tan(0.5 * camera.fov_y_deg * M_PI / 180.0);
}

geometry::Rgb scaled(geometry::Rgb c, double f) {
  const auto s = [f](std::uint8_t x) { return static_cast<std::uint8_t>(std::clamp(x * f, 0.0, 255.0)); };
  return {s(c.r), s(c.g), s(c.b)};
}

// The camera, once its picture is known to have pixels.
const Camera& checked(const Camera& camera) {
  if (camera.width <= 0 || camera.height <= 0)
    throw std::invalid_argument("a picture of " + std::to_string(camera.width) + " x " + std::to_string(camera.height) +
                                " pixels");
  return camera;
}

}  // namespace

Camera cameraOnto(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& direction, int width, int height,
                  double fov_y_deg) {
  Camera camera;
  camera.width = width, camera.height = height, camera.fov_y_deg = fov_y_deg;
  camera.target = box.center();
  camera.eye = camera.target + direction.normalized();
  const Eigen::Matrix3d R = cameraAxes(camera);
  // A corner o from the centre is in the picture when |o.right| / (o.forward + d) is within the
  // half-width's tangent (and the same upright): the least eye distance d that holds for all.
  const double tan_y = std::tan(0.5 * fov_y_deg * M_PI / 180.0), tan_x = tan_y * width / height;
  double d = kNear;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d o = R * (box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - camera.target);
    d = std::max({d, std::abs(o.x()) / tan_x - o.z(), std::abs(o.y()) / tan_y - o.z(), kNear - o.z()});
  }
  camera.eye = camera.target - R.row(2).transpose() * d * 1.04;  // a margin round the box
  return camera;
}

ShadedView::ShadedView(const Camera& camera, geometry::Rgb background)
    : camera_(checked(camera)),
      R_camera_world_(cameraAxes(camera)),
      focal_px_(focalPixels(camera)),
      image_(camera.width, camera.height, background),
      depth_(static_cast<std::size_t>(camera.width) * camera.height, 0.0f) {
  // From over the camera's right shoulder, above it: faces towards the viewer and up are lit.
  light_world_ =
      (-R_camera_world_.row(2) - 0.9 * R_camera_world_.row(1) + 0.35 * R_camera_world_.row(0)).normalized().transpose();
}

std::optional<Eigen::Vector3d> ShadedView::project(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d p = R_camera_world_ * (p_world - camera_.eye);
  if (p.z() < kNear) return std::nullopt;
  return Eigen::Vector3d(0.5 * camera_.width + focal_px_ * p.x() / p.z(),
                         0.5 * camera_.height + focal_px_ * p.y() / p.z(), p.z());
}

// The depth buffer holds 1 / depth (0 where nothing is): it interpolates linearly across a
// projected triangle, where depth itself does not.
template <class Plot>
void ShadedView::fillTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                              geometry::Rgb colour, bool front_only, Plot&& plot) {
  const auto pa = project(a), pb = project(b), pc = project(c);
  if (!pa || !pb || !pc) return;  // the camera stands outside the cell: nothing is cut by its near plane
  const Eigen::Vector3d normal = (b - a).cross(c - a);
  if (!(normal.norm() > 0.0)) return;
  const std::array<Eigen::Vector3d, 3> p{*pa, *pb, *pc};
  // Twice the signed area on the screen; rows run down, so a face wound counter-clockwise seen
  // from outside (TriangleMesh's winding) and turned to the camera has a negative one.
  const double area = (p[1].x() - p[0].x()) * (p[2].y() - p[0].y()) - (p[1].y() - p[0].y()) * (p[2].x() - p[0].x());
  if (area == 0.0 || (front_only && area > 0.0)) return;
  const geometry::Rgb lit =
      scaled(colour, kAmbient + (1.0 - kAmbient) * std::abs(normal.normalized().dot(light_world_)));
  // Barycentric weight k at (x, y) = ex[k] x + ey[k] y + e0[k]: the edge opposite corner k over the area.
  std::array<double, 3> ex, ey, e0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d &from = p[(k + 1) % 3], &to = p[(k + 2) % 3];
    ex[k] = -(to.y() - from.y()) / area;
    ey[k] = (to.x() - from.x()) / area;
    e0[k] = -(ex[k] * from.x() + ey[k] * from.y());
  }
  const int u0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
  const int u1 = std::min(camera_.width - 1, static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
  const int v0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
  const int v1 = std::min(camera_.height - 1, static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
  for (int v = v0; v <= v1; ++v) {
    const double x = u0 + 0.5, y = v + 0.5;  // pixel centres
    double w0 = ex[0] * x + ey[0] * y + e0[0], w1 = ex[1] * x + ey[1] * y + e0[1], w2 = ex[2] * x + ey[2] * y + e0[2];
    const std::size_t row = static_cast<std::size_t>(v) * camera_.width;
    for (int u = u0; u <= u1; ++u, w0 += ex[0], w1 += ex[1], w2 += ex[2])
      if (w0 >= 0 && w1 >= 0 && w2 >= 0) plot(row + u, w0 / p[0].z() + w1 / p[1].z() + w2 / p[2].z(), lit);
  }
}

void ShadedView::drawMesh(const geometry::TriangleMesh& mesh, const geometry::Pose& T_world_mesh, geometry::Rgb colour,
                          double opacity) {
  std::vector<Eigen::Vector3d> world;
  world.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) world.push_back(T_world_mesh * v);
  if (opacity >= 1.0) {
    for (const auto& t : mesh.triangles)
      fillTriangle(world[t.x()], world[t.y()], world[t.z()], colour, false,
                   [&](std::size_t i, double inverse_depth, Rgb lit) {
                     if (inverse_depth < depth_[i]) return;
                     depth_[i] = static_cast<float>(inverse_depth);
                     image_.pixels[i] = lit;
                   });
    return;
  }
  // Translucent: in each pixel the mesh's nearest face turned to the camera, if it is in front of
  // what is drawn, blended once (however many of its faces the pixel looks through).
  layer_depth_.assign(depth_.size(), 0.0f);
  layer_colour_.resize(depth_.size());
  for (const auto& t : mesh.triangles)
    fillTriangle(world[t.x()], world[t.y()], world[t.z()], colour, true,
                 [&](std::size_t i, double inverse_depth, Rgb lit) {
                   if (inverse_depth < depth_[i] || inverse_depth <= layer_depth_[i]) return;
                   layer_depth_[i] = static_cast<float>(inverse_depth);
                   layer_colour_[i] = lit;
                 });
  const auto mix = [opacity](std::uint8_t over, std::uint8_t under) {
    return static_cast<std::uint8_t>(std::lround(opacity * over + (1.0 - opacity) * under));
  };
  for (std::size_t i = 0; i < depth_.size(); ++i) {
    if (layer_depth_[i] <= 0.0f) continue;
    Rgb& pixel = image_.pixels[i];
    const Rgb& over = layer_colour_[i];
    pixel = {mix(over.r, pixel.r), mix(over.g, pixel.g), mix(over.b, pixel.b)};
  }
}

void ShadedView::drawLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b, geometry::Rgb colour, double width) {
  const auto pa = project(a), pb = project(b);
  if (!pa || !pb) return;
  const double r = 0.5 * width, length = (pb->head<2>() - pa->head<2>()).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * length)));  // every half pixel along it
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    const Eigen::Vector2d at = (1 - s) * pa->head<2>() + s * pb->head<2>();
    const double inverse_depth = kLineLift * ((1 - s) / pa->z() + s / pb->z());
    for (int v = static_cast<int>(std::floor(at.y() - r)); v <= static_cast<int>(std::ceil(at.y() + r)); ++v)
      for (int u = static_cast<int>(std::floor(at.x() - r)); u <= static_cast<int>(std::ceil(at.x() + r)); ++u)
        if (u >= 0 && v >= 0 && u < camera_.width && v < camera_.height &&
            (Eigen::Vector2d(u + 0.5, v + 0.5) - at).norm() <= r) {
          float& stored = depth_[static_cast<std::size_t>(v) * camera_.width + u];
          if (inverse_depth < stored) continue;
          stored = static_cast<float>(inverse_depth);
          image_.at(u, v) = colour;
        }
  }
}

}  // namespace cellplan::app
