#include "joint_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

#include "markup.h"

namespace cellplan::app {
namespace {

using geometry::Rgb;
using Points = std::vector<Eigen::Vector2d>;

constexpr Rgb kCurve{31, 90, 170}, kLimit{205, 35, 35}, kCap{225, 135, 10}, kFrame{150, 150, 150}, kBand{236, 238, 242},
    kText{40, 40, 40}, kFaint{120, 120, 120};
// A panel, in pixels: the title line, the position plot, the velocity plot, the time labels.
constexpr double kPanelWidth = 560, kLabels = 50, kTitle = 32, kPositionHeight = 84, kGap = 6, kVelocityHeight = 64,
                 kTimeLabels = 18, kPanelHeight = kTitle + kPositionHeight + kGap + kVelocityHeight + kTimeLabels,
                 kColumnGap = 24, kMargin = 12, kHeader = 26;
constexpr double kStill = 1e-6;  // rad or m: a joint whose range over the plan is below this does not move

std::string number(double x, int decimals = 3) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, std::abs(x) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : x);
  return text;
}

// What the two back ends draw: pixels, y down.
class Canvas {
 public:
  enum class Anchor { kStart, kMiddle, kEnd };
  virtual ~Canvas() = default;
  virtual void rect(double x, double y, double w, double h, Rgb fill) = 0;
  virtual void line(const Points& points, Rgb colour, double width, bool dashed) = 0;
  virtual void text(double x, double y, const std::string& s, Rgb colour, double size, Anchor anchor) = 0;
  // The time cursor the page moves with its timeline, from the plot's start x0 to its end x1.
  virtual void cursor(double /*x0*/, double /*x1*/, double /*top*/, double /*bottom*/) {}
};

class SvgCanvas : public Canvas {
 public:
  std::string body;
  void rect(double x, double y, double w, double h, Rgb fill) override {
    body += "<rect x=\"" + number(x, 1) + "\" y=\"" + number(y, 1) + "\" width=\"" + number(w, 1) + "\" height=\"" +
            number(h, 1) + "\" fill=\"" + colour(fill) + "\"/>";
  }
  void line(const Points& points, Rgb c, double width, bool dashed) override {
    body += "<polyline fill=\"none\" stroke=\"" + colour(c) + "\" stroke-width=\"" + number(width, 1) + "\"" +
            (dashed ? " stroke-dasharray=\"6 4\"" : "") + " points=\"";
    for (const auto& p : points) body += number(p.x(), 1) + "," + number(p.y(), 1) + " ";
    body += "\"/>";
  }
  void text(double x, double y, const std::string& s, Rgb c, double size, Anchor anchor) override {
    static const char* anchors[] = {"start", "middle", "end"};
    body += "<text x=\"" + number(x, 1) + "\" y=\"" + number(y, 1) + "\" font-size=\"" + number(size, 1) +
            "\" fill=\"" + colour(c) + "\" text-anchor=\"" + anchors[static_cast<int>(anchor)] + "\">" +
            escapedMarkup(s) + "</text>";
  }
  void cursor(double x0, double x1, double top, double bottom) override {
    body += "<line class=\"cursor\" data-x0=\"" + number(x0, 2) + "\" data-x1=\"" + number(x1, 2) + "\" x1=\"" +
            number(x0, 1) + "\" x2=\"" + number(x0, 1) + "\" y1=\"" + number(top, 1) + "\" y2=\"" + number(bottom, 1) +
            "\" stroke=\"#111\" stroke-width=\"1.2\"/>";
  }

 private:
  static std::string colour(Rgb c) {
    char text[8];
    std::snprintf(text, sizeof text, "#%02x%02x%02x", c.r, c.g, c.b);
    return text;
  }
};

// Draws straight into the picture's R, G, B samples (OpenCV's order does not matter: the
// colours are given in the picture's).
class PictureCanvas : public Canvas {
 public:
  explicit PictureCanvas(geometry::Image<Rgb>& picture)
      : mat_(picture.height, picture.width, CV_8UC3, picture.pixels.data()) {}
  void rect(double x, double y, double w, double h, Rgb fill) override {
    cv::rectangle(mat_, cv::Point2d(x, y), cv::Point2d(x + w, y + h), scalar(fill), cv::FILLED);
  }
  void line(const Points& points, Rgb c, double width, bool dashed) override {
    const int thickness = std::max(1, static_cast<int>(std::lround(width)));
    for (std::size_t i = 1; i < points.size(); ++i) {
      const Eigen::Vector2d a = points[i - 1], b = points[i];
      if (!dashed) {
        cv::line(mat_, at(a), at(b), scalar(c), thickness, cv::LINE_AA);
        continue;
      }
      const double length = (b - a).norm();
      for (double s = 0; s < length; s += 10)  // 6 on, 4 off, as the SVG's dash array
        cv::line(mat_, at(a + (b - a) * (s / length)), at(a + (b - a) * (std::min(s + 6, length) / length)), scalar(c),
                 thickness, cv::LINE_AA);
    }
  }
  void text(double x, double y, const std::string& s, Rgb c, double size, Anchor anchor) override {
    const double scale = size / 24.0;  // Hershey simplex at scale 1: ~22 px from baseline to cap
    int baseline = 0;
    const cv::Size extent = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    const double shift = anchor == Anchor::kStart ? 0.0 : anchor == Anchor::kMiddle ? 0.5 * extent.width : extent.width;
    cv::putText(mat_, s, at({x - shift, y}), cv::FONT_HERSHEY_SIMPLEX, scale, scalar(c), 1, cv::LINE_AA);
  }

 private:
  static cv::Scalar scalar(Rgb c) { return cv::Scalar(c.r, c.g, c.b); }
  static cv::Point at(const Eigen::Vector2d& p) {
    return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
  }
  cv::Mat mat_;
};

// One quantity over the plan in display units: a joint's position and velocity, or a hand's opening.
struct Series {
  std::string name, unit, rate_unit;
  std::vector<double> position, velocity;
  std::optional<std::pair<double, double>> limits;  // lower, upper; none for a joint without
  double velocity_limit = 0, cap = 0;               // 0: none
  int decimals = 3;
};

struct Panel {
  Series series;
  int column = 0, row = 0;
};

struct Layout {
  std::vector<double> t;            // the samples' times, shared by every series
  std::vector<double> step_starts;  // and the plan's end
  std::vector<Panel> panels;
  std::vector<std::string> column_titles;
  std::string still;  // the joints that do not move, named under the plots
  double width = 0, height = 0, duration = 0;
};

Series seriesOf(const JointPlotInput& in, const std::vector<execution::PlanSample>& samples, int v, std::string name,
                double scale, const std::string& unit, int decimals) {
  const geometry::RobotModel& robot = *in.robot;
  Series s{std::move(name), unit, unit + "/s", {}, {}, std::nullopt, 0, 0, decimals};
  for (const auto& p : samples) s.position.push_back(scale * p.q[v]), s.velocity.push_back(scale * p.qd[v]);
  const double lower = scale * robot.lowerLimits()[v], upper = scale * robot.upperLimits()[v];
  if (std::isfinite(lower) && std::isfinite(upper) && upper > lower) s.limits = {{lower, upper}};
  s.velocity_limit = scale * robot.velocityLimits()[v];
  s.cap = scale * in.limits->velocity[v];
  return s;
}

bool moves(const Series& s) {
  const auto [lo, hi] = std::minmax_element(s.position.begin(), s.position.end());
  return lo != s.position.end() && *hi - *lo > kStill;
}

Layout layout(const JointPlotInput& in) {
  if (!in.robot || !in.timed || !in.limits)
    throw std::invalid_argument("joint plots need a robot, a timed plan and its limits");
  const geometry::RobotModel& robot = *in.robot;
  const std::vector<execution::PlanSample> samples = in.timed->curveSamples(in.sample_period);
  if (samples.empty()) throw std::invalid_argument("joint plots of a plan without steps");
  Layout out;
  for (const auto& s : samples) out.t.push_back(s.t);
  for (const auto& step : in.timed->steps) out.step_starts.push_back(step.start);
  out.duration = in.timed->duration();
  out.step_starts.push_back(out.duration);
  const auto joint = [&](int v) {
    const bool prismatic = robot.joint(robot.variableJoint(v)).type == geometry::JointType::kPrismatic;
    return seriesOf(in, samples, v, robot.variableName(v), 1.0, prismatic ? "m" : "rad", 3);
  };
  // A column per arm: its joints shoulder to wrist, then its hand's opening.
  std::set<int> in_arm;
  int rows = 0;
  for (const auto& arm : robot.arms()) {
    const int column = static_cast<int>(out.column_titles.size());
    out.column_titles.push_back(arm.name + " arm (" + robot.armGroup(arm).name + ")");
    int row = 0;
    for (int v : robot.armGroup(arm).variables) out.panels.push_back({joint(v), column, row++}), in_arm.insert(v);
    if (arm.hand) {
      // The opening between the fingers is twice the finger joint's travel (the executor's
      // setHandWidth takes the same), in mm.
      const geometry::JointGroup& hand = robot.groups()[*arm.hand];
      const int v = hand.variables.front();
      for (int h : hand.variables) in_arm.insert(h);
      out.panels.push_back(
          {seriesOf(in, samples, v, arm.name + " hand opening (2 x " + robot.variableName(v) + ")", 2000.0, "mm", 1),
           column, row++});
    }
    rows = std::max(rows, row);
  }
  const int columns = std::max<int>(1, static_cast<int>(out.column_titles.size()));
  if (out.column_titles.empty()) out.column_titles.push_back("joints");
  // The body (chest, head): the joints that move, below the arms, a row across the columns each.
  int k = 0;
  for (int v = 0; v < robot.variableCount(); ++v) {
    if (in_arm.count(v)) continue;
    Series s = joint(v);
    if (moves(s)) {
      out.panels.push_back({std::move(s), k % columns, rows + k / columns});
      ++k;
    } else {
      out.still += (out.still.empty() ? "" : ", ") + robot.variableName(v);
    }
  }
  rows += (k + columns - 1) / columns;
  out.width = 2 * kMargin + columns * kPanelWidth + (columns - 1) * kColumnGap;
  out.height = kHeader + rows * kPanelHeight + kMargin + (out.still.empty() ? 0 : 16);
  return out;
}

// A tick spacing of 1, 2 or 5 times a power of ten giving about `count` ticks over `span`.
double tickStep(double span, int count) {
  const double raw = span / count, power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * power >= raw) return m * power;
  return 10 * power;
}

// The closest the position comes to a limit, and the fastest it moves against its limit.
std::string summary(const Series& s) {
  const auto [lo, hi] = std::minmax_element(s.position.begin(), s.position.end());
  double peak = 0;
  for (double v : s.velocity) peak = std::max(peak, std::abs(v));
  std::string text;
  if (s.limits) {
    const double to_lower = *lo - s.limits->first, to_upper = s.limits->second - *hi;
    text = "closest to a limit " + number(std::min(to_lower, to_upper), s.decimals) + " " + s.unit + " (" +
           (to_lower < to_upper ? "lower" : "upper") + ")";
  } else {
    text = "no position limits";
  }
  text += ", peak " + number(peak, s.decimals) + " " + s.rate_unit;
  if (s.velocity_limit > 0) text += " (" + number(100 * peak / s.velocity_limit, 0) + "% of its limit)";
  return text;
}

void drawPanel(Canvas& c, const Layout& L, const Panel& panel) {
  const Series& s = panel.series;
  const double x = kMargin + panel.column * (kPanelWidth + kColumnGap), y = kHeader + panel.row * kPanelHeight;
  const double px = x + kLabels, pw = kPanelWidth - kLabels - 4, py = y + kTitle, vy = py + kPositionHeight + kGap;
  const auto X = [&](double t) { return px + (L.duration > 0 ? t / L.duration : 0.0) * pw; };
  c.text(x, y + 13, s.name, kText, 12, Canvas::Anchor::kStart);
  c.text(px, y + 27, summary(s), kFaint, 10, Canvas::Anchor::kStart);

  // The steps: every other one shaded, its number at the top where it is wide enough to carry it.
  for (std::size_t i = 0; i + 1 < L.step_starts.size(); ++i) {
    const double a = X(L.step_starts[i]), b = X(L.step_starts[i + 1]);
    if (i % 2 == 1) {
      c.rect(a, py, b - a, kPositionHeight, kBand);
      c.rect(a, vy, b - a, kVelocityHeight, kBand);
    }
    if (b - a >= 12) c.text(0.5 * (a + b), py + 9, std::to_string(i + 1), kFaint, 8, Canvas::Anchor::kMiddle);
  }

  // Position: the axis spans the limits (and the motion, should it ever leave them).
  const auto [lo_it, hi_it] = std::minmax_element(s.position.begin(), s.position.end());
  double lo = *lo_it, hi = *hi_it;
  if (s.limits) lo = std::min(lo, s.limits->first), hi = std::max(hi, s.limits->second);
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double pad = 0.08 * (hi - lo);
  lo -= pad, hi += pad;
  const auto P = [&](double q) { return py + (hi - q) / (hi - lo) * kPositionHeight; };
  // Velocity: the axis spans the joint's limit (and the motion).
  double vmax = std::max(s.velocity_limit, s.cap);
  for (double v : s.velocity) vmax = std::max(vmax, std::abs(v));
  if (vmax <= 0) vmax = 1;
  vmax *= 1.12;
  const auto V = [&](double v) { return vy + (vmax - v) / (2 * vmax) * kVelocityHeight; };

  const auto horizontal = [&](double at_y, Rgb colour, bool dashed) {
    c.line({{px, at_y}, {px + pw, at_y}}, colour, 1.2, dashed);
  };
  if (s.limits) {
    horizontal(P(s.limits->second), kLimit, true);
    horizontal(P(s.limits->first), kLimit, true);
    // Each label inside the plot, on the side of its line away from the frame.
    c.text(px + 4, P(s.limits->second) + 11, "upper limit " + number(s.limits->second, s.decimals) + " " + s.unit,
           kLimit, 9, Canvas::Anchor::kStart);
    c.text(px + 4, P(s.limits->first) - 4, "lower limit " + number(s.limits->first, s.decimals) + " " + s.unit, kLimit,
           9, Canvas::Anchor::kStart);
  }
  horizontal(V(0), kFrame, false);
  if (s.velocity_limit > 0) {
    horizontal(V(s.velocity_limit), kLimit, true);
    horizontal(V(-s.velocity_limit), kLimit, true);
    c.text(px + 4, V(s.velocity_limit) + 11,
           "velocity limit +/-" + number(s.velocity_limit, s.decimals) + " " + s.rate_unit, kLimit, 9,
           Canvas::Anchor::kStart);
  }
  if (s.cap > 0 && s.cap < s.velocity_limit * (1 - 1e-6)) {
    horizontal(V(s.cap), kCap, true);
    horizontal(V(-s.cap), kCap, true);
    c.text(px + pw - 4, V(-s.cap) + 10, "timed to +/-" + number(s.cap, s.decimals) + " " + s.rate_unit, kCap, 9,
           Canvas::Anchor::kEnd);
  }
  // The frames and their scales.
  for (const auto& [top, height] : {std::pair{py, kPositionHeight}, std::pair{vy, kVelocityHeight}})
    c.line({{px, top}, {px + pw, top}, {px + pw, top + height}, {px, top + height}, {px, top}}, kFrame, 1, false);
  c.text(px - 4, P(hi - pad) + 4, number(hi - pad, s.decimals), kFaint, 9, Canvas::Anchor::kEnd);
  c.text(px - 4, P(lo + pad) + 4, number(lo + pad, s.decimals), kFaint, 9, Canvas::Anchor::kEnd);
  c.text(px - 4, py + 0.5 * kPositionHeight + 4, s.unit, kFaint, 9, Canvas::Anchor::kEnd);
  c.text(px - 4, vy + 0.5 * kVelocityHeight + 4, s.rate_unit, kFaint, 9, Canvas::Anchor::kEnd);

  Points position, velocity;
  for (std::size_t i = 0; i < L.t.size(); ++i) {
    position.emplace_back(X(L.t[i]), P(s.position[i]));
    velocity.emplace_back(X(L.t[i]), V(s.velocity[i]));
  }
  c.line(position, kCurve, 1.5, false);
  c.line(velocity, kCurve, 1.5, false);

  // The time axis under the velocity plot.
  const double step = L.duration > 0 ? tickStep(L.duration, 8) : 1;
  for (double t = 0; t <= L.duration + 1e-9; t += step) {
    c.line({{X(t), vy + kVelocityHeight}, {X(t), vy + kVelocityHeight + 3}}, kFrame, 1, false);
    c.text(X(t), vy + kVelocityHeight + 13, number(t, step < 1 ? 1 : 0) + (t + step > L.duration + 1e-9 ? " s" : ""),
           kFaint, 9, Canvas::Anchor::kMiddle);
  }
  c.cursor(X(0), X(L.duration), py, vy + kVelocityHeight);
}

void draw(Canvas& c, const Layout& L) {
  for (std::size_t k = 0; k < L.column_titles.size(); ++k)
    c.text(kMargin + k * (kPanelWidth + kColumnGap) + kLabels, 17, L.column_titles[k], kText, 14,
           Canvas::Anchor::kStart);
  for (const Panel& p : L.panels) drawPanel(c, L, p);
  if (!L.still.empty())
    c.text(kMargin, L.height - kMargin, "Not moving in this plan: " + L.still, kFaint, 11, Canvas::Anchor::kStart);
}

}  // namespace

std::string jointPlotsSvg(const JointPlotInput& input) {
  const Layout L = layout(input);
  SvgCanvas canvas;
  draw(canvas, L);
  return "<svg class=\"joint-plots\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + number(L.width, 0) + " " +
         number(L.height, 0) + "\" width=\"" + number(L.width, 0) + "\" height=\"" + number(L.height, 0) +
         "\" data-duration=\"" + number(L.duration, 4) + "\" font-family=\"sans-serif\">" + canvas.body + "</svg>";
}

geometry::Image<geometry::Rgb> jointPlotsPicture(const JointPlotInput& input) {
  const Layout L = layout(input);
  geometry::Image<Rgb> picture(static_cast<int>(std::ceil(L.width)), static_cast<int>(std::ceil(L.height)),
                               Rgb{255, 255, 255});
  PictureCanvas canvas(picture);
  draw(canvas, L);
  return picture;
}

}  // namespace cellplan::app
