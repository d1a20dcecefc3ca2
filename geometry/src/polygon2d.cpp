#include "geometry/polygon2d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellplan::geometry {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

double signedArea(const Polygon2d& polygon) {
  double area = 0.0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) area += cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * area;
}

bool contains(const Polygon2d& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, n = polygon.size(), j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

double distanceToBoundary(const Polygon2d& polygon, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i)
    d = std::min(d, segmentDistance(p, polygon[i], polygon[(i + 1) % n]));
  return d;
}

Polygon2d clipConvex(const Polygon2d& subject, const Polygon2d& clip) {
  Polygon2d out = subject;
  for (std::size_t i = 0, n = clip.size(); i < n && !out.empty(); ++i) {
    const Eigen::Vector2d a = clip[i], b = clip[(i + 1) % n];
    auto inside = [&](const Eigen::Vector2d& p) { return cross(b - a, p - a) >= 0.0; };
    Polygon2d in = std::move(out);
    out.clear();
    for (std::size_t k = 0, m = in.size(); k < m; ++k) {
      const Eigen::Vector2d& p = in[k];
      const Eigen::Vector2d& q = in[(k + 1) % m];
      const bool p_in = inside(p), q_in = inside(q);
      if (p_in) out.push_back(p);
      if (p_in != q_in) {
        const double t = cross(b - a, a - p) / cross(b - a, q - p);
        out.push_back(p + t * (q - p));
      }
    }
  }
  return out;
}

bool containsConvex(const Polygon2d& outer, const Polygon2d& inner, double margin) {
  // Every corner of `inner` inside and clear of the edges, and no corner of `outer` inside
  // `inner`: then no edge of `outer` can cut through the convex `inner`.
  for (const auto& p : inner) {
    if (!contains(outer, p) || distanceToBoundary(outer, p) < margin) return false;
  }
  for (const auto& p : outer) {
    if (contains(inner, p) || distanceToBoundary(inner, p) < margin) return false;
  }
  return true;
}

Polygon2d offsetPolygon(const Polygon2d& p, double d) {
  const std::size_t n = p.size();
  Polygon2d out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = p[(i + n - 1) % n], b = p[i], c = p[(i + 1) % n];
    const Eigen::Vector2d e1 = (b - a).normalized(), e2 = (c - b).normalized();
    const Eigen::Vector2d n1(e1.y(), -e1.x()), n2(e2.y(), -e2.x());  // outward for counter-clockwise
    Eigen::Vector2d m = n1 + n2;
    if (m.norm() < 1e-9) {
      out[i] = b + d * n1;
      continue;
    }
    m.normalize();
    const double len = std::min(std::abs(d) / std::max(m.dot(n1), 1e-9), 2 * std::abs(d));
    out[i] = b + (d < 0 ? -len : len) * m;
  }
  return out;
}

}  // namespace cellplan::geometry
