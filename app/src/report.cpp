#include "report.h"

#include <algorithm>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "geometry/file_io.h"
#include "geometry/kinematics.h"
#include "geometry/png_io.h"
#include "planning/object_carry.h"

namespace cellplan::app {
namespace {

// An orthographic view: two world axes onto the image, metres to pixels.
struct View {
  int u_axis, v_axis;  // world axes along the image's right and up
  double u_sign, v_sign;
  Eigen::Vector2d lo, hi;
  int width = 900, height = 0;
  double scale = 1;
  View(int u, double us, int v, double vs, Eigen::Vector2d lo_, Eigen::Vector2d hi_)
      : u_axis(u), v_axis(v), u_sign(us), v_sign(vs), lo(lo_), hi(hi_) {
    scale = width / (hi.x() - lo.x());
    height = static_cast<int>((hi.y() - lo.y()) * scale);
  }
  cv::Point at(const Eigen::Vector3d& p) const {
    const double u = u_sign * p[u_axis], v = v_sign * p[v_axis];
    return {static_cast<int>((u - lo.x()) * scale), static_cast<int>((hi.y() - v) * scale)};
  }
};

std::vector<cv::Point> outline(const View& view, const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point> projected, hull;
  for (const auto& p : points) projected.push_back(view.at(p));
  cv::convexHull(projected, hull);
  return hull;
}

void drawRobot(cv::Mat& image, const View& view, const geometry::RobotModel& robot, const Eigen::VectorXd& q,
               const cv::Scalar& colour, int thickness) {
  geometry::KinematicsData kin(robot);
  geometry::forwardKinematics(robot, q, kin);
  for (const auto& joint : robot.joints())
    cv::line(image, view.at(kin.linkPose(joint.parent).translation()), view.at(kin.linkPose(joint.child).translation()), colour,
             thickness, cv::LINE_AA);
}

cv::Mat drawCell(const View& view, const ReportInput& in, bool robot_too) {
  cv::Mat image(view.height, view.width, CV_8UC3, cv::Scalar(250, 250, 250));
  // Support surfaces (filled, by height), then obstacles (outlined), then the object and its path.
  std::vector<const geometry::SupportSurface*> surfaces;
  for (const auto& s : in.scene->support_surfaces) surfaces.push_back(&s);
  std::sort(surfaces.begin(), surfaces.end(), [](auto* a, auto* b) { return a->height < b->height; });
  for (const auto* s : surfaces) {
    std::vector<cv::Point> poly;
    for (const auto& p : s->polygon) poly.push_back(view.at(p));
    if (view.v_axis == 2) {
      cv::polylines(image, std::vector<std::vector<cv::Point>>{outline(view, s->polygon)}, true, cv::Scalar(200, 140, 60), 3);
    } else {
      cv::fillPoly(image, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(240, 215, 170));
      cv::polylines(image, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(200, 140, 60), 2, cv::LINE_AA);
      cv::putText(image, s->id, poly.front() + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(140, 90, 40), 1, cv::LINE_AA);
    }
  }
  for (const auto& o : in.scene->obstacles) {
    if (o.kind == "support_slab") continue;
    if (o.kind == "unknown") {
      // The space no camera saw: each cell's outline shaded grey at a quarter's strength, so that
      // the cell stays legible under it.
      cv::Mat shade = image.clone();
      for (const geometry::TriangleMesh& piece : geometry::connectedPieces(*o.mesh))
        cv::fillPoly(shade, std::vector<std::vector<cv::Point>>{outline(view, piece.vertices)}, cv::Scalar(150, 150, 150), cv::LINE_AA);
      cv::addWeighted(shade, 0.25, image, 0.75, 0.0, image);
      continue;
    }
    cv::polylines(image, std::vector<std::vector<cv::Point>>{outline(view, o.mesh->vertices)}, true, cv::Scalar(110, 110, 110), 2,
                  cv::LINE_AA);
  }
  if (robot_too && in.plan && !in.plan->steps.empty())
    drawRobot(image, view, *in.robot, in.plan->steps.front().path.front(), cv::Scalar(150, 150, 150), 2);
  for (std::size_t i = 1; i < in.object_path.size(); ++i)
    cv::line(image, view.at(in.object_path[i - 1]), view.at(in.object_path[i]), cv::Scalar(40, 40, 220), 2, cv::LINE_AA);
  cv::circle(image, view.at(in.initial.translation()), 7, cv::Scalar(40, 160, 40), cv::FILLED, cv::LINE_AA);
  cv::circle(image, view.at(in.target.translation()), 7, cv::Scalar(40, 40, 220), 2, cv::LINE_AA);
  return image;
}

// OpenCV draws in B, G, R; a PNG holds R, G, B.
void writePicture(const std::filesystem::path& file, const cv::Mat& bgr) {
  geometry::Image<geometry::Rgb> rgb(bgr.cols, bgr.rows);
  cv::Mat rgb_view(bgr.rows, bgr.cols, CV_8UC3, rgb.pixels.data());
  cv::cvtColor(bgr, rgb_view, cv::COLOR_BGR2RGB);
  geometry::writePng(file, rgb);
}

}  // namespace

std::vector<Eigen::Vector3d> objectPath(const geometry::RobotModel& robot, const planning::Plan& plan, const geometry::Pose& initial,
                                        geometry::Pose* final_pose) {
  planning::ObjectCarry carry(robot, initial);
  std::vector<Eigen::Vector3d> path;
  for (const auto& step : plan.steps) {
    for (const auto& q : step.path) path.push_back(carry.at(q).translation());
    carry.finish(step);
  }
  if (final_pose) *final_pose = carry.pose();
  return path;
}

void writeReport(const std::filesystem::path& dir, const ReportInput& in) {
  Eigen::AlignedBox3d box;
  for (const auto& s : in.scene->support_surfaces)
    for (const auto& p : s.polygon) box.extend(p);
  for (const auto& o : in.scene->obstacles)
    for (const auto& v : o.mesh->vertices) box.extend(v);
  box.extend(Eigen::Vector3d(-0.15, 0, 0.5));  // the robot's chest and head
  const Eigen::Vector3d pad(0.08, 0.08, 0.08);
  // From above: world y to the left, x up the image (the robot at the bottom).
  const View top(1, -1.0, 0, 1.0, {-(box.max().y() + pad.y()), box.min().x() - pad.x()},
                 {-(box.min().y() - pad.y()), box.max().x() + pad.x()});
  // From the front, standing across the table facing the robot: its left (+y) on our right.
  const View front(1, 1.0, 2, 1.0, {box.min().y() - pad.y(), box.min().z() - pad.z()}, {box.max().y() + pad.y(), box.max().z() + pad.z()});
  writePicture(dir / "top.png", drawCell(top, in, true));
  writePicture(dir / "front.png", drawCell(front, in, true));

  // Key frames: the robot at the end of each step, from the front, a small panel each.
  const int cols = 4, n = static_cast<int>(in.plan->steps.size()), rows = (n + cols - 1) / cols;
  const double shrink = 0.4;
  const int w = static_cast<int>(front.width * shrink), h = static_cast<int>(front.height * shrink);
  cv::Mat sheet(std::max(1, rows) * h, cols * w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int k = 0; k < n; ++k) {
    cv::Mat panel = drawCell(front, in, false);
    drawRobot(panel, front, *in.robot, in.plan->steps[static_cast<std::size_t>(k)].path.back(), cv::Scalar(30, 30, 30), 3);
    cv::Mat scaled;
    cv::resize(panel, scaled, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    const auto& step = in.plan->steps[static_cast<std::size_t>(k)];
    cv::putText(scaled, std::to_string(k) + " " + std::string(planning::toString(step.kind)) + " " + step.arm, {6, 18},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 160), 1, cv::LINE_AA);
    scaled.copyTo(sheet(cv::Rect((k % cols) * w, (k / cols) * h, w, h)));
  }
  writePicture(dir / "keyframes.png", sheet);

  std::string html = "<!doctype html><html><head><meta charset=\"utf-8\"><title>cellplan run</title><style>"
                     "body{font-family:sans-serif;margin:2em;max-width:1000px}table{border-collapse:collapse}"
                     "td{border:1px solid #ccc;padding:4px 8px;vertical-align:top}img{max-width:100%;border:1px solid #ddd}"
                     "</style></head><body><h1>cellplan run</h1><h2>What happened</h2><table>";
  for (const auto& [stage, what] : in.figures) html += "<tr><td><b>" + stage + "</b></td><td>" + what + "</td></tr>";
  html += "</table><h2>The cell from above</h2><p>Support surfaces blue, obstacles grey, the robot at its start pose; "
          "the object starts at the green dot and its path (red) ends at the target (red ring).</p><img src=\"top.png\">"
          "<h2>From the front</h2><img src=\"front.png\"><h2>Key frames (end of each step)</h2><img src=\"keyframes.png\">";
  if (!in.graph_file.empty())
    html += "<h2>Manipulation graph</h2><p>Components and the edges between them; the solution's in red.</p>" +
            (in.graph_file.ends_with(".svg") ? "<img src=\"" + in.graph_file + "\">" : "<p><a href=\"" + in.graph_file + "\">" + in.graph_file + "</a> (Graphviz)</p>");
  html += "<p>Files: scene.json and meshes in <code>cell/</code>, <code>plan.json</code>, <code>trajectory.json</code>, "
          "<code>execution.log</code>.</p></body></html>\n";
  geometry::writeFileAtomically(dir / "report.html", html);
}

}  // namespace cellplan::app
