#include "perception/support_surfaces.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "geometry/polygon2d.h"
#include "pcl_conversions.h"

namespace cellplan::perception {
namespace {

struct PlaneFit {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  // in-plane principal axes
};

// Least-squares plane of the points (PCA), normal turned towards `up`.
PlaneFit fitPlane(const PointCloud& cloud, const std::vector<std::size_t>& idx, const Eigen::Vector3d& up) {
  PlaneFit f;
  for (std::size_t i : idx) f.centroid += cloud.points[i].cast<double>();
  f.centroid /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i : idx) {
    const Eigen::Vector3d d = cloud.points[i].cast<double>() - f.centroid;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
  f.normal = eig.eigenvectors().col(0);
  if (f.normal.dot(up) < 0) f.normal = -f.normal;
  f.u = eig.eigenvectors().col(2);
  f.v = f.normal.cross(f.u);
  return f;
}

// The occupancy grid a plane's regions are traced on: cells on the plane's (u, v) axes from
// (umin, vmin), less a pad of empty cells around the plane's points.
struct PlaneGrid {
  const PlaneFit& plane;
  double umin, vmin, cell;
  int pad, cols, rows;
  cv::Point cellOf(const Eigen::Vector2d& p) const {
    return {static_cast<int>((p.x() - umin) / cell) + pad, static_cast<int>((p.y() - vmin) / cell) + pad};
  }
  Eigen::Vector2d uvOf(const cv::Point& c) const { return {umin + (c.x - pad + 0.5) * cell, vmin + (c.y - pad + 0.5) * cell}; }
  Eigen::Vector3d pointOf(const cv::Point& c) const {
    const Eigen::Vector2d q = uvOf(c);
    return plane.centroid + q.x() * plane.u + q.y() * plane.v;
  }
  bool contains(const cv::Point& c) const { return c.x >= 0 && c.y >= 0 && c.x < cols && c.y < rows; }
};

// What the cloud holds in the column over each cell of a plane's grid: whether anything was seen
// on or above the plane there, and where on the plane the points clear of it stand.
class Columns {
 public:
  Columns(const PointCloud& cloud, const PlaneGrid& grid, double tolerance) : grid_(grid), seen_(cv::Mat::zeros(grid.rows, grid.cols, CV_8U)) {
    // The points clear of the plane, by cell (a counting sort: start_[cell] .. start_[cell + 1]).
    std::vector<std::pair<int, Eigen::Vector2d>> clear;
    for (const Eigen::Vector3f& point : cloud.points) {
      if (!point.allFinite()) continue;
      const Eigen::Vector3d d = point.cast<double>() - grid.plane.centroid;
      const double h = grid.plane.normal.dot(d);
      if (h < -tolerance) continue;
      const Eigen::Vector2d uv(grid.plane.u.dot(d), grid.plane.v.dot(d));
      const cv::Point cell = grid.cellOf(uv);
      if (!grid.contains(cell)) continue;
      seen_.at<std::uint8_t>(cell) = 1;
      if (h > tolerance) clear.emplace_back(cell.y * grid.cols + cell.x, uv);
    }
    start_.assign(static_cast<std::size_t>(grid.rows) * grid.cols + 1, 0);
    for (const auto& [cell, uv] : clear) ++start_[cell + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    std::vector<int> next(start_.begin(), start_.end() - 1);
    standing_.resize(clear.size());
    for (const auto& [cell, uv] : clear) standing_[next[cell]++] = uv;
  }
  bool seen(const cv::Point& c) const { return seen_.at<std::uint8_t>(c) != 0; }
  // Something was seen standing over the cell.
  bool occupied(const cv::Point& c) const { return start_[index(c)] != start_[index(c) + 1]; }
  // Something was seen standing within `radius` of the column through the cell's centre.
  bool occupiedNearCentre(const cv::Point& c, double radius) const {
    const Eigen::Vector2d centre = grid_.uvOf(c);
    for (int k = start_[index(c)]; k < start_[index(c) + 1]; ++k)
      if ((standing_[k] - centre).norm() <= radius) return true;
    return false;
  }

 private:
  std::size_t index(const cv::Point& c) const { return static_cast<std::size_t>(c.y) * grid_.cols + c.x; }
  const PlaneGrid& grid_;
  cv::Mat seen_;
  std::vector<int> start_;
  std::vector<Eigen::Vector2d> standing_;
};

// Beyond the hull of what was seen of a plane, walls hide strips of it (a box's floor along the
// walls between it and the camera). A cell outside `mask` is such a strip's when it was hidden in
// every view and nothing was seen standing over it: a wall's foot has the wall's top and faces
// above it, the strip beside it only empty or unseen space up to the line of sight. A strip next
// to the region is taken when what bounds it was seen: the region, or things standing on the
// plane. One that runs into space seen through or not seen at all (or off the grid) is the shadow
// of something over a plane that may end under it: left out. A taken strip reaches the foot of
// what hid it: the hidden cells beside it whose centre is clear of what stands there (its points
// sit half a voxel, `edge_allowance`, inside its faces) are the plane's too, as a seen edge's cell
// is. Returns the number of cells added to `mask`.
int fillHiddenStrips(const PlaneGrid& grid, const Columns& columns, const HiddenTest& hidden, double edge_allowance, cv::Mat& mask) {
  // A cell beside the region: hidden with nothing over it (a strip's), hidden under something
  // standing there, not hidden and something was seen there, or nothing was; kTaken: a taken strip's.
  enum Kind : std::uint8_t { kUnknown, kRegion, kStrip, kUnderSomething, kSeen, kOpen, kTaken };
  cv::Mat kind = cv::Mat::zeros(grid.rows, grid.cols, CV_8U);
  const auto kindOf = [&](const cv::Point& c) {
    std::uint8_t& k = kind.at<std::uint8_t>(c);
    if (k != kUnknown) return static_cast<Kind>(k);
    if (mask.at<std::uint8_t>(c)) k = kRegion;
    else if (hidden(grid.pointOf(c))) k = columns.occupied(c) ? kUnderSomething : kStrip;
    else k = columns.seen(c) ? kSeen : kOpen;
    return static_cast<Kind>(k);
  };
  const cv::Point steps[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};  // 4-connected: no slipping between a wall's diagonal cells
  const auto besideKind = [&](const cv::Point& c, Kind k) {
    return std::any_of(std::begin(steps), std::end(steps), [&](const cv::Point& s) { return kind.at<std::uint8_t>(c + s) == k; });
  };
  const auto interior = [&](const cv::Point& c) { return c.x > 0 && c.y > 0 && c.x + 1 < grid.cols && c.y + 1 < grid.rows; };
  std::vector<cv::Point> strip, queue, feet;
  for (int r = 1; r + 1 < grid.rows; ++r)
    for (int col = 1; col + 1 < grid.cols; ++col) {
      const cv::Point seed(col, r);
      const bool beside_region = std::any_of(std::begin(steps), std::end(steps), [&](const cv::Point& s) { return mask.at<std::uint8_t>(seed + s) != 0; });
      if (!beside_region || kindOf(seed) != kStrip) continue;  // a taken or left strip's cells are no longer kStrip
      strip.clear(), queue.assign(1, seed);
      kind.at<std::uint8_t>(seed) = kTaken;  // for now: marks it visited
      bool bounded = true;
      while (!queue.empty()) {
        const cv::Point c = queue.back();
        queue.pop_back();
        strip.push_back(c);
        for (const cv::Point& s : steps) {
          const cv::Point n = c + s;
          if (!interior(n)) {
            bounded = false;
            continue;
          }
          const Kind k = kindOf(n);
          if (k == kOpen) bounded = false;
          if (k != kStrip) continue;
          kind.at<std::uint8_t>(n) = kTaken;
          queue.push_back(n);
        }
      }
      if (!bounded)
        for (const cv::Point& c : strip) kind.at<std::uint8_t>(c) = kOpen;  // its cells bound no other strip
    }
  int added = 0;
  for (int r = 1; r + 1 < grid.rows; ++r)
    for (int col = 1; col + 1 < grid.cols; ++col) {
      const cv::Point c(col, r);
      if (kind.at<std::uint8_t>(c) == kTaken) {
        mask.at<std::uint8_t>(c) = 255, ++added;
      } else if (kind.at<std::uint8_t>(c) == kUnderSomething && besideKind(c, kTaken) && !columns.occupiedNearCentre(c, edge_allowance)) {
        feet.push_back(c);
      }
    }
  for (const cv::Point& c : feet) mask.at<std::uint8_t>(c) = 255;
  return added + static_cast<int>(feet.size());
}

}  // namespace

std::vector<FoundSurface> findSupportSurfaces(const PointCloud& cloud, const Eigen::Vector3d& up_in,
                                              const SupportSurfaceOptions& o, const HiddenTest& hidden) {
  const Eigen::Vector3d up = up_in.normalized();
  const double cos_tilt = std::cos(o.max_tilt_deg * M_PI / 180.0);
  const Eigen::Vector3f upf = up.cast<float>();

  // Candidates: points facing up. Their heights go into a histogram whose peaks are planes.
  std::vector<std::size_t> candidates;
  if (cloud.hasNormals()) {
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.points[i].allFinite() && cloud.normals[i].allFinite() && cloud.normals[i].dot(upf) >= cos_tilt)
        candidates.push_back(i);
  }
  std::vector<FoundSurface> found;
  if (candidates.size() < 10) return found;

  std::vector<double> height(cloud.size(), 0.0);  // along up, once
  for (std::size_t i : candidates) height[i] = up.dot(cloud.points[i].cast<double>());
  const double bin = o.plane_tolerance / 3.0;
  std::vector<char> taken(cloud.size(), 0);
  // A plane needs at least as many points as a minimal surface holds at the cloud's density;
  // the density is not known here, so a small floor is used and the area test below decides.
  const std::size_t min_points = 30;
  for (int round = 0; round < 64; ++round) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i : candidates)
      if (!taken[i]) {
        const double h = height[i];
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    if (!std::isfinite(lo)) break;
    const int bins = static_cast<int>((hi - lo) / bin) + 1;
    std::vector<int> histogram(bins, 0);
    for (std::size_t i : candidates)
      if (!taken[i]) ++histogram[static_cast<int>((height[i] - lo) / bin)];
    // Window sums over +-tolerance: the number of points a level plane at that height would hold.
    int best = -1, best_count = 0;
    for (int b = 0, count = 0; b < bins; ++b) {
      count = 0;
      for (int k = std::max(0, b - 3); k <= std::min(bins - 1, b + 3); ++k) count += histogram[k];
      if (count > best_count) best_count = count, best = b;
    }
    if (best < 0 || static_cast<std::size_t>(best_count) < min_points) break;
    const double h0 = lo + (best + 0.5) * bin;

    std::vector<std::size_t> slice;  // the points the peak's window counted
    for (std::size_t i : candidates)
      if (!taken[i] && std::abs(height[i] - h0) <= 3.5 * bin) slice.push_back(i);
    std::vector<std::size_t> inliers = slice;
    PlaneFit plane = fitPlane(cloud, inliers, up);
    // Refit on the points near the fitted plane: a slightly tilted plane spans more than one
    // height bin, and the first slice finds its true normal.
    for (int it = 0; it < 3 && plane.normal.dot(up) >= cos_tilt; ++it) {
      std::vector<std::size_t> next;
      for (std::size_t i : candidates)
        if (!taken[i] && std::abs(plane.normal.dot(cloud.points[i].cast<double>() - plane.centroid)) <= o.plane_tolerance)
          next.push_back(i);
      if (next.size() < min_points) break;
      const bool settled = next == inliers;
      inliers = std::move(next);
      if (settled) break;  // the same points: the same plane
      plane = fitPlane(cloud, inliers, up);
    }
    if (plane.normal.dot(up) < cos_tilt) {
      // Several small level patches at one height (box tops side by side) fit no single plane
      // well: keep the level slice, split it into regions, and let each region fit its own.
      inliers = std::move(slice);
      plane = fitPlane(cloud, inliers, up);
      plane.normal = up;
      plane.u = (std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(up).normalized();
      plane.v = up.cross(plane.u);
    }
    // The plane's points whose normal is unknown or rough (beside walls and at edges, where the
    // normal's window straddles two surfaces) belong to it too, if they lie next to its up-facing
    // points.
    {
      // The cells of the plane's own points, as a bitmap over their extent on the plane.
      std::vector<char> in(cloud.size(), 0);
      double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
      for (std::size_t i : inliers) {
        in[i] = 1;
        const Eigen::Vector3d d = cloud.points[i].cast<double>() - plane.centroid;
        const double u = plane.u.dot(d), v = plane.v.dot(d);
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      }
      const int nu = static_cast<int>((u1 - u0) / o.cell) + 3, nv = static_cast<int>((v1 - v0) / o.cell) + 3;
      std::vector<char> near(static_cast<std::size_t>(nu) * nv, 0);
      const auto cell = [&](const Eigen::Vector3d& d, int& cu, int& cv) {
        cu = static_cast<int>(std::floor((plane.u.dot(d) - u0) / o.cell)) + 1;
        cv = static_cast<int>(std::floor((plane.v.dot(d) - v0) / o.cell)) + 1;
        return cu >= 0 && cv >= 0 && cu < nu && cv < nv;
      };
      for (std::size_t i : inliers) {
        int cu, cv;
        if (!cell(cloud.points[i].cast<double>() - plane.centroid, cu, cv)) continue;
        for (int du = -1; du <= 1; ++du)
          for (int dv = -1; dv <= 1; ++dv)
            if (cu + du >= 0 && cv + dv >= 0 && cu + du < nu && cv + dv < nv)
              near[static_cast<std::size_t>(cv + dv) * nu + cu + du] = 1;
      }
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (in[i] || taken[i] || !cloud.points[i].allFinite()) continue;
        // A wall's face (normal within ~20 degrees of level) is not the plane, however close.
        if (cloud.hasNormals() && cloud.normals[i].allFinite() && std::abs(cloud.normals[i].dot(upf)) < 0.35f) continue;
        const Eigen::Vector3d d = cloud.points[i].cast<double>() - plane.centroid;
        if (std::abs(plane.normal.dot(d)) > o.plane_tolerance) continue;
        int cu, cv;
        if (cell(d, cu, cv) && near[static_cast<std::size_t>(cv) * nu + cu]) inliers.push_back(i);
      }
    }
    for (std::size_t i : inliers) taken[i] = 1;

    // Regions on the plane: an occupancy grid, closed over small gaps, traced by its outer contours.
    double umin = 1e9, vmin = 1e9, umax = -1e9, vmax = -1e9;
    std::vector<Eigen::Vector2d> uv(inliers.size());
    for (std::size_t k = 0; k < inliers.size(); ++k) {
      const Eigen::Vector3d d = cloud.points[inliers[k]].cast<double>() - plane.centroid;
      uv[k] = {plane.u.dot(d), plane.v.dot(d)};
      umin = std::min(umin, uv[k].x()), umax = std::max(umax, uv[k].x());
      vmin = std::min(vmin, uv[k].y()), vmax = std::max(vmax, uv[k].y());
    }
    // The pad holds the closing's reach and, with views, the hidden strips beyond the points.
    const int pad = o.close_cells + 2 + (hidden ? static_cast<int>(std::ceil(o.hidden_reach / o.cell)) : 0);
    const PlaneGrid grid{plane, umin, vmin, o.cell, pad, static_cast<int>((umax - umin) / o.cell) + 1 + 2 * pad,
                         static_cast<int>((vmax - vmin) / o.cell) + 1 + 2 * pad};
    const int rows = grid.rows, cols = grid.cols;
    const auto cellOf = [&](const Eigen::Vector2d& p) { return grid.cellOf(p); };
    const auto uvOf = [&](const cv::Point& c) { return grid.uvOf(c); };
    std::optional<Columns> columns;  // of this plane, once a region needs them
    cv::Mat occupancy = cv::Mat::zeros(rows, cols, CV_8U);
    for (const Eigen::Vector2d& p : uv) occupancy.at<std::uint8_t>(cellOf(p)) = 255;
    if (o.close_cells > 0) {
      const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * o.close_cells + 1, 2 * o.close_cells + 1));
      cv::morphologyEx(occupancy, occupancy, cv::MORPH_CLOSE, kernel);
    }
    // One-cell spurs (stray points, a row of cells through a gap in a wall) are not surface.
    cv::morphologyEx(occupancy, occupancy, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(occupancy, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::Mat region = cv::Mat::zeros(rows, cols, CV_32S);
    for (std::size_t c = 0; c < contours.size(); ++c)
      cv::drawContours(region, contours, static_cast<int>(c), cv::Scalar(static_cast<int>(c) + 1), cv::FILLED);
    std::vector<std::vector<std::size_t>> members(contours.size());
    for (std::size_t k = 0; k < inliers.size(); ++k) {
      const int r = region.at<int>(cellOf(uv[k]));
      if (r > 0) members[r - 1].push_back(inliers[k]);
    }
    for (std::size_t c = 0; c < contours.size(); ++c) {
      if (members[c].size() < min_points) continue;
      std::vector<cv::Point> outline = contours[c];
      if (hidden) {
        // Within the hull of the region, the cells hidden behind what stands on the plane are
        // the plane too; beyond it, the strips the walls standing on it hide.
        std::vector<cv::Point> hull;
        cv::convexHull(contours[c], hull);
        cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8U);
        cv::drawContours(mask, contours, static_cast<int>(c), cv::Scalar(255), cv::FILLED);
        const int seen_cells = cv::countNonZero(mask);
        cv::Mat in_hull = cv::Mat::zeros(rows, cols, CV_8U);
        cv::fillConvexPoly(in_hull, hull, cv::Scalar(255));
        int added = 0;
        for (int r = 0; r < rows; ++r)
          for (int col = 0; col < cols; ++col) {
            if (!in_hull.at<std::uint8_t>(r, col) || mask.at<std::uint8_t>(r, col)) continue;
            if (hidden(grid.pointOf({col, r}))) mask.at<std::uint8_t>(r, col) = 255, ++added;
          }
        if (!columns) columns.emplace(cloud, grid, o.plane_tolerance);
        added += fillHiddenStrips(grid, *columns, hidden, o.edge_allowance, mask);
        // More hidden than seen is no longer "the plane goes on under what stands on it": keep
        // what was seen.
        if (added > 0 && added <= seen_cells) {
          std::vector<std::vector<cv::Point>> grown;
          cv::findContours(mask, grown, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
          outline = *std::max_element(grown.begin(), grown.end(), [](const auto& a, const auto& b) { return cv::contourArea(a) < cv::contourArea(b); });
        }
      }
      std::vector<cv::Point> simple;
      cv::approxPolyDP(outline, simple, o.simplify / o.cell, true);
      if (simple.size() < 3) continue;
      geometry::Polygon2d poly;
      for (const cv::Point& p : simple) poly.push_back(uvOf(p));
      if (geometry::signedArea(poly) < 0) std::reverse(poly.begin(), poly.end());
      poly = geometry::offsetPolygon(poly, o.edge_allowance);
      const double area = geometry::signedArea(poly);
      if (area < o.min_area) continue;

      FoundSurface s;
      s.inliers = members[c];
      const PlaneFit own = fitPlane(cloud, s.inliers, up);
      if (own.normal.dot(up) < cos_tilt) continue;  // a sloped patch, not a support
      double ss = 0;
      for (std::size_t i : s.inliers) ss += std::pow(own.normal.dot(cloud.points[i].cast<double>() - own.centroid), 2);
      s.rms = std::sqrt(ss / static_cast<double>(s.inliers.size()));
      geometry::SupportSurface& out = s.surface;
      out.normal = own.normal;
      out.offset = -own.normal.dot(own.centroid);
      // The outline, traced in the first fit's frame, lifted onto this region's own plane.
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const Eigen::Vector2d& p : poly) {
        Eigen::Vector3d q = plane.centroid + p.x() * plane.u + p.y() * plane.v;
        q -= (own.normal.dot(q) + out.offset) * own.normal;
        out.polygon.push_back(q);
        centre += q;
      }
      // Counter-clockwise seen from above: (u, v, normal) is right-handed, and the normal is up.
      out.area_m2 = area;
      out.height = up.dot(centre / static_cast<double>(out.polygon.size()));
      found.push_back(std::move(s));
    }
  }
  std::sort(found.begin(), found.end(), [](const FoundSurface& a, const FoundSurface& b) { return a.surface.area_m2 > b.surface.area_m2; });
  for (std::size_t i = 0; i < found.size(); ++i) found[i].surface.id = "surface_" + std::to_string(i);
  return found;
}

Eigen::Vector3d dominantPlaneNormal(const PointCloud& cloud, const Eigen::Vector3f& viewpoint, double distance_threshold,
                                    std::size_t* inliers) {
  PointCloud valid = selectPoints(cloud, [&](std::size_t i) { return cloud.points[i].allFinite(); });
  auto pcl_cloud = toPcl(valid);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(distance_threshold);
  seg.setMaxIterations(500);
  seg.setOptimizeCoefficients(true);
  seg.setInputCloud(pcl_cloud);
  pcl::PointIndices idx;
  pcl::ModelCoefficients coefficients;
  seg.segment(idx, coefficients);
  if (inliers) *inliers = idx.indices.size();
  if (coefficients.values.size() != 4) return Eigen::Vector3d::Zero();
  Eigen::Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  n.normalize();
  const Eigen::Vector3d on_plane = valid.points[static_cast<std::size_t>(idx.indices.front())].cast<double>();
  if (n.dot(viewpoint.cast<double>() - on_plane) < 0) n = -n;  // a supporting plane is seen from above
  return n;
}

}  // namespace cellplan::perception
