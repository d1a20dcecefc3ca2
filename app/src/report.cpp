#include "report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "console/cell_views.h"
#include "console/json_text.h"
#include "execution/timed_plan.h"
#include "geometry/file_io.h"
#include "geometry/kinematics.h"
#include "geometry/png_io.h"
#include "joint_plots.h"
#include "markup.h"
#include "planning/object_carry.h"
#include "shaded_view.h"

namespace cellplan::app {
namespace {

using geometry::Rgb;

// The console's colours (console/web/src/view.js), so that the pictures and the 3D view agree.
constexpr Rgb kBackground{223, 229, 236}, kObstacle{138, 150, 168}, kSurface{53, 176, 90}, kUnknown{150, 150, 150},
    kRobot{201, 210, 222}, kObject{208, 52, 44}, kPath{200, 30, 30};
// Perceived objects: distinct from the cell's grey and from the object moved, so that they are seen.
constexpr Rgb kPerceivedObjects[] = {{226, 148, 32}, {62, 118, 214}, {148, 80, 196}, {32, 160, 170}, {196, 170, 40}};
constexpr int kSupersample = 2;              // pixels rendered per picture pixel, each way: smooth edges
constexpr int kShapeSegments = 16;           // round shapes' facets: enough at a picture's scale
constexpr std::size_t kCloudPoints = 30000;  // the cloud in the 3D view: a third of the console's, for the file's size
constexpr double kFrameStep = 0.1;           // s between the 3D timeline's frames (the console's)

// The robot's collision shapes as triangles in their link frames, made once for every picture.
using RobotMeshes = std::vector<std::pair<geometry::LinkId, geometry::TriangleMesh>>;

RobotMeshes robotMeshes(const geometry::RobotModel& robot) {
  RobotMeshes out;
  for (std::size_t i = 0; i < robot.links().size(); ++i) {
    const geometry::Link& link = robot.links()[i];
    if (link.collision.empty()) continue;
    geometry::TriangleMesh mesh;
    for (const auto& shape : link.collision) {
      geometry::TriangleMesh part = geometry::triangulated(shape.geometry, kShapeSegments);
      for (auto& v : part.vertices) v = shape.pose * v;
      geometry::appendMesh(mesh, part);
    }
    out.emplace_back(geometry::LinkId(static_cast<std::uint32_t>(i)), std::move(mesh));
  }
  return out;
}

// What one picture shows: the robot at q, the object at its pose; the overview pictures also the
// object's path and, faint, where it is put down.
struct Moment {
  Eigen::VectorXd q;
  geometry::Pose T_world_object;
  bool overview = false;
};

struct Pictures {
  const ReportInput& in;
  RobotMeshes robot = robotMeshes(*in.robot);
  Eigen::AlignedBox3d box = Eigen::AlignedBox3d();  // what every picture frames (empty to start)

  geometry::Image<Rgb> draw(const Eigen::Vector3d& from, int width, int height, const Moment& m) const {
    ShadedView view(cameraOnto(box, from, kSupersample * width, kSupersample * height), kBackground);
    for (const auto& o : in.scene->obstacles)
      if (o.kind != "unknown")
        view.drawMesh(*o.mesh, geometry::Pose::Identity(), o.kind == "support_slab" ? kSurface : kObstacle);
    geometry::KinematicsData kinematics(*in.robot);
    geometry::forwardKinematics(*in.robot, m.q, kinematics);
    for (const auto& [link, mesh] : robot) view.drawMesh(mesh, kinematics.linkPose(link), kRobot);
    if (in.object) view.drawMesh(*in.object->mesh, m.T_world_object, kObject);
    // The other objects perceived, each in a colour of its own against the grey of the cell.
    for (std::size_t k = 0; k < in.scene->objects.size(); ++k) {
      const geometry::PerceivedObject& o = in.scene->objects[k];
      if (o.id != in.moved_object) view.drawMesh(*o.mesh, o.pose, kPerceivedObjects[k % std::size(kPerceivedObjects)]);
    }
    if (m.overview && in.object) {
      for (std::size_t i = 1; i < in.object_path.size(); ++i)
        view.drawLine(in.object_path[i - 1], in.object_path[i], kPath, 2.0 * kSupersample);
      view.drawMesh(*in.object->mesh, in.target, kObject, 0.35);
    }
    // The space no camera saw: a faint haze over what is behind it, drawn last.
    for (const auto& o : in.scene->obstacles)
      if (o.kind == "unknown") view.drawMesh(*o.mesh, geometry::Pose::Identity(), kUnknown, 0.12);
    geometry::Image<Rgb> picture(width, height);
    cv::resize(cv::Mat(view.image().height, view.image().width, CV_8UC3, const_cast<Rgb*>(view.image().pixels.data())),
               cv::Mat(height, width, CV_8UC3, picture.pixels.data()), cv::Size(width, height), 0, 0, cv::INTER_AREA);
    if (m.overview) labelSurfaces(picture, cameraOnto(box, from, width, height));
    return picture;
  }

  // Each support surface's id at its centre (of area: a polygon cut open round a cage has most of
  // its corners there).
  void labelSurfaces(geometry::Image<Rgb>& picture, const Camera& camera) const {
    const ShadedView projection(camera, kBackground);
    cv::Mat mat(picture.height, picture.width, CV_8UC3, picture.pixels.data());
    for (const auto& s : in.scene->support_surfaces) {
      Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
      double area = 0.0;
      for (std::size_t i = 0; i < s.polygon.size(); ++i) {
        const Eigen::Vector3d &a = s.polygon[i], &b = s.polygon[(i + 1) % s.polygon.size()];
        const double cross = a.x() * b.y() - b.x() * a.y();
        area += cross;
        weighted += cross * (a.head<2>() + b.head<2>());
      }
      if (std::abs(area) < 1e-12) continue;
      const auto at =
          projection.project(Eigen::Vector3d(weighted.x() / (3 * area), weighted.y() / (3 * area), s.height));
      if (at)
        cv::putText(mat, s.id, cv::Point(static_cast<int>(at->x()) - 20, static_cast<int>(at->y())),
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 80, 40), 1, cv::LINE_AA);
    }
  }
};

// From above, behind the robot (it at the bottom, the table beyond it); and from the front, across
// the table from the robot, as the console first shows it.
const Eigen::Vector3d kFromAbove(-0.2, 0.0, 1.0), kFromFront(1.75, -0.75, 1.05);

// The robot at the end of each step, from the front, a small panel each, four to a row.
geometry::Image<Rgb> keyframes(const Pictures& pictures, const ReportInput& in) {
  const int cols = 4, w = 360, h = 240, n = static_cast<int>(in.plan->steps.size()),
            rows = std::max(1, (n + cols - 1) / cols);
  geometry::Image<Rgb> sheet(cols * w, rows * h, Rgb{255, 255, 255});
  cv::Mat mat(sheet.height, sheet.width, CV_8UC3, sheet.pixels.data());
  planning::ObjectCarry carry(*in.robot, in.initial);
  for (int k = 0; k < n; ++k) {
    const planning::PlanStep& step = in.plan->steps[static_cast<std::size_t>(k)];
    geometry::Image<Rgb> panel = pictures.draw(kFromFront, w, h, {step.path.back(), carry.at(step.path.back()), false});
    carry.finish(step);
    cv::Mat view(h, w, CV_8UC3, panel.pixels.data());
    cv::putText(view, std::to_string(k + 1) + " " + std::string(planning::toString(step.kind)) + " " + step.arm,
                {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(160, 0, 0), 1, cv::LINE_AA);
    view.copyTo(mat(cv::Rect((k % cols) * w, (k / cols) * h, w, h)));
  }
  return sheet;
}

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k) v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? digits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

std::string dataUri(const std::string& type, const std::filesystem::path& file) {
  return "data:" + type + ";base64," + base64(geometry::readTextFile(file));
}

// The data the page's script draws: the console's own views of the scene, the robot and the
// plan's timeline. In a <script> element: no "<" may stand in it, and in JSON one need not
// (it only appears inside strings, where \u003c is the same character).
std::string pageData(const ReportInput& in, const execution::TimedPlan& timed) {
  nlohmann::json plan = console::timelineView(*in.robot, *in.plan, timed, in.initial, kFrameStep);
  plan["target"] = console::poseArray(in.target);
  const nlohmann::json data{{"scene", console::sceneView(*in.scene, *in.object, in.initial)},
                            {"robot", console::robotView(*in.robot)},
                            {"plan", plan},
                            {"cloud", in.cloud ? base64(console::displayCloud(*in.cloud, kCloudPoints)) : ""}};
  std::string text;
  for (char c : console::jsonText(data)) {
    if (c == '<')
      text += "\\u003c";
    else
      text += c;
  }
  return text;
}

// The bundled script, safe inside a <script> element: "</script", in any case, would end it
// ("<\/" is the same in a JavaScript string, template or regular expression, the only places it
// can stand).
std::string inlineScript(const std::string& script) {
  std::string out = script, lower = script;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (std::size_t at = lower.rfind("</script"); at != std::string::npos;
       at = at == 0 ? std::string::npos : lower.rfind("</script", at - 1))
    out.replace(at, 2, "<\\/");
  return out;
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", s);
  return text;
}

constexpr const char* kStyle =
    "body{font:14px/1.4 system-ui,sans-serif;color:#1d2430;margin:1.5em auto;max-width:1200px;padding:0 1em}"
    "table{border-collapse:collapse}td{border:1px solid #ccd3dd;padding:4px 8px;vertical-align:top}"
    "img,svg{max-width:100%;height:auto;border:1px solid #e2e6ec;background:#fff}"
    "#stage{border:1px solid #ccd3dd}#view{width:100%;height:560px;display:block;background:#dfe5ec}"
    "#timeline{display:flex;align-items:center;gap:8px;padding:4px 10px;background:#fff;border-top:1px solid #ccd3dd}"
    "#scrub{flex:1}#steps{columns:3;padding-left:28px}#steps li{cursor:pointer}#steps "
    "li.now{font-weight:bold;color:#0b57d0}"
    ".note{color:#3f4b5c}#view-note{padding:8px;background:#fff3cd}"
    "@media print{#stage,#steps,.screen{display:none}h2.page{break-before:page}}";

}  // namespace

std::vector<Eigen::Vector3d> objectPath(const geometry::RobotModel& robot, const planning::Plan& plan,
                                        const geometry::Pose& initial, geometry::Pose* final_pose) {
  planning::ObjectCarry carry(robot, initial);
  std::vector<Eigen::Vector3d> path;
  for (const auto& step : plan.steps) {
    for (const auto& q : step.path) path.push_back(carry.at(q).translation());
    carry.finish(step);
  }
  if (final_pose) *final_pose = carry.pose();
  return path;
}

std::string figuresTable(const std::vector<std::pair<std::string, std::string>>& figures) {
  std::string html = "<table>";
  for (const auto& [what, text] : figures)
    html += "<tr><td><b>" + escapedMarkup(what) + "</b></td><td>" + escapedMarkup(text) + "</td></tr>";
  return html + "</table>";
}

void writeFailureReport(const std::filesystem::path& dir, const FailureReportInput& failure) {
  std::string html =
      "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>cellplan run: failed</title><style>" +
      std::string(kStyle) +
      "#failure{padding:10px;background:#fde2e1;border:1px solid #d0342c}</style></head><body><h1>cellplan run: "
      "failed</h1><p id=\"failure\"><b>Failed in " +
      escapedMarkup(failure.stage) + ":</b> <span id=\"reason\">" + escapedMarkup(failure.reason) +
      "</span></p><h2>What was done and assumed</h2>" + figuresTable(failure.figures);
  if (!failure.components.empty()) {
    html +=
        "<h2>The manipulation graph's holds per component</h2><p class=\"note\">A plan goes from the start's "
        "component to the target's through edges between components; where none links them, there is no plan.</p>"
        "<table>";
    for (const auto& [name, holds] : failure.components)
      html += "<tr><td>" + escapedMarkup(name) + "</td><td class=\"n\">" + std::to_string(holds) + " holds</td></tr>";
    html += "</table>";
  }
  if (failure.scene && failure.robot) {
    ReportInput in;
    in.scene = failure.scene, in.robot = failure.robot, in.object = failure.object, in.initial = failure.initial;
    in.moved_object = failure.moved_object;
    Pictures pictures{in};
    for (const auto& o : in.scene->obstacles)
      if (o.kind != "unknown")
        for (const auto& v : o.mesh->vertices) pictures.box.extend(v);
    const Moment start{failure.robot->defaultConfiguration(), failure.initial, true};
    geometry::writePng(dir / "top.png", pictures.draw(kFromAbove, 900, 640, start));
    geometry::writePng(dir / "front.png", pictures.draw(kFromFront, 900, 600, start));
    html += "<h2>The perceived cell</h2><p class=\"note\">Green: support surfaces; grey: the cell's obstacles; in " +
            std::string("colour: the objects perceived") + (failure.object ? "; red: the object to move" : "") +
            "; faint: space no camera saw; the robot where it starts.</p><h3>From above</h3><img id=\"top\" "
            "alt=\"the perceived cell from above\" src=\"" +
            dataUri("image/png", dir / "top.png") +
            "\"><h3>From the front</h3><img alt=\"the perceived cell from the " + "front\" src=\"" +
            dataUri("image/png", dir / "front.png") + "\">";
  } else {
    html += "<p class=\"note\">No cell was perceived: the run ended before.</p>";
  }
  if (!failure.graph_file.empty() && std::filesystem::is_regular_file(dir / failure.graph_file)) {
    const std::filesystem::path graph = dir / failure.graph_file;
    html += "<h2>Manipulation graph</h2>" +
            std::string(failure.graph_file.ends_with(".svg")
                            ? "<img alt=\"the manipulation graph\" src=\"" + dataUri("image/svg+xml", graph) + "\">"
                            : "<p><a href=\"" + escapedMarkup(failure.graph_file) + "\">" +
                                  escapedMarkup(failure.graph_file) + "</a></p>");
  }
  html +=
      "<p class=\"note\">Beside this file: what was written before it failed (<code>cell/</code> with scene.json, "
      "<code>summary.json</code>).</p></body></html>\n";
  geometry::writeFileAtomically(dir / "report.html", html);
}

void writeReport(const std::filesystem::path& dir, const ReportInput& in) {
  if (!in.scene || !in.robot || !in.plan || !in.object || in.plan->steps.empty())
    throw std::invalid_argument("a report needs a scene, a robot, an object and a plan with steps");
  if (in.limits.velocity.size() != in.robot->variableCount())
    throw std::invalid_argument("a report needs the velocity caps the plan was timed to, one per joint: " +
                                std::to_string(in.limits.velocity.size()) + " for " +
                                std::to_string(in.robot->variableCount()));
  const Eigen::VectorXd& start = in.plan->steps.front().path.front();

  // The still pictures frame the cell (what perception saw of it: not the haze of the unseen),
  // the robot where it starts, and the object's path.
  Pictures pictures{in};
  for (const auto& o : in.scene->obstacles)
    if (o.kind != "unknown")
      for (const auto& v : o.mesh->vertices) pictures.box.extend(v);
  geometry::KinematicsData kinematics(*in.robot);
  geometry::forwardKinematics(*in.robot, start, kinematics);
  for (const auto& [link, mesh] : pictures.robot)
    for (const auto& v : mesh.vertices) pictures.box.extend(kinematics.linkPose(link) * v);
  for (const auto& p : in.object_path) pictures.box.extend(p);
  const Moment overview{start, in.initial, true};
  geometry::writePng(dir / "top.png", pictures.draw(kFromAbove, 900, 640, overview));
  geometry::writePng(dir / "front.png", pictures.draw(kFromFront, 900, 600, overview));
  geometry::writePng(dir / "keyframes.png", keyframes(pictures, in));

  const execution::TimedPlan timed = execution::timePlan(*in.plan, in.limits);
  const JointPlotInput plots{in.robot, &timed, &in.limits};
  geometry::writePng(dir / "joints.png", jointPlotsPicture(plots));

  const bool has_script = !in.page_script.empty() && std::filesystem::is_regular_file(in.page_script);
  std::string html = "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>cellplan run: " +
                     escapedMarkup(in.plan->style) + "</title><style>" + kStyle +
                     "</style></head><body><h1>cellplan run</h1><h2>What happened</h2>" + figuresTable(in.figures) +
                     "<h2>What was assumed</h2>" + figuresTable(in.assumptions);
  html +=
      "<h2 class=\"screen\">The cell in 3D</h2><p class=\"note screen\">The perceived cell (green: support "
      "surfaces; grey: obstacles; "
      "faint: space no camera saw), the robot from its collision shapes, the object (red; faint where it is put down). "
      "Drag "
      "to turn the view, scroll to zoom, right-drag to pan; the slider and &#9654; run the plan.</p>"
      "<div id=\"stage\"><canvas id=\"view\"></canvas><p id=\"view-note\"" +
      std::string(has_script
                      ? " hidden>"
                      : ">The 3D view is not in this report: its script (" + escapedMarkup(in.page_script.string()) +
                            ") was not found when the report was written. Build the console's page "
                            "(scripts/setup.sh installs its npm packages).") +
      "</p><div id=\"timeline\"><button id=\"play\" disabled>&#9654;</button><input id=\"scrub\" type=\"range\" "
      "min=\"0\" max=\"0\" "
      "value=\"0\" disabled><span id=\"time\"></span><span id=\"step-now\"></span></div></div><ol id=\"steps\"></ol>";
  html +=
      "<h2 class=\"page\">Joints against their limits</h2><p class=\"note\">Each joint's position (top) and velocity "
      "(below) over the plan's " +
      seconds(timed.duration()) +
      " s: red dashes are the robot model's limits, orange the velocity the plan was timed to; steps are numbered and "
      "shaded in turn; the black line is the 3D view's time.</p>" +
      jointPlotsSvg(plots);
  html +=
      "<h2 class=\"page\">Pictures</h2><h3>The cell from above</h3><p class=\"note\">The robot at its start; the "
      "object's path in red, the object "
      "faint where it is put down.</p><img alt=\"the cell from above\" src=\"" +
      dataUri("image/png", dir / "top.png") + "\"><h3>From the front</h3><img alt=\"the cell from the front\" src=\"" +
      dataUri("image/png", dir / "front.png") +
      "\"><h3>The end of each step</h3><img alt=\"the robot at the end of each step\" src=\"" +
      dataUri("image/png", dir / "keyframes.png") + "\">";
  if (!in.graph_file.empty()) {
    html +=
        "<h2>Manipulation graph</h2><p class=\"note\">Components and the edges between them; the solution's in "
        "red.</p>";
    const std::filesystem::path graph = dir / in.graph_file;
    html += in.graph_file.ends_with(".svg") && std::filesystem::is_regular_file(graph)
                ? "<img alt=\"the manipulation graph\" src=\"" + dataUri("image/svg+xml", graph) + "\">"
                : "<p><a href=\"" + escapedMarkup(in.graph_file) + "\">" + escapedMarkup(in.graph_file) +
                      "</a> (Graphviz)</p>";
  }
  html +=
      "<p class=\"note\">Beside this file: scene.json and meshes in <code>cell/</code>, <code>plan.json</code>, "
      "<code>trajectory.json</code>, <code>execution.log</code>; the pictures as top.png, front.png, keyframes.png, "
      "joints.png.</p>";
  if (has_script)
    html += "<script id=\"report-data\" type=\"application/json\">" + pageData(in, timed) + "</script><script>" +
            inlineScript(geometry::readTextFile(in.page_script)) + "</script>";
  html += "</body></html>\n";
  geometry::writeFileAtomically(dir / "report.html", html);
}

}  // namespace cellplan::app
