#include "perception/support_surfaces.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "geometry/polygon2d.h"
#include "pcl_conversions.h"
#include "voxel_hash.h"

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
  Eigen::Vector2d uvOf(const cv::Point& c) const {
    return {umin + (c.x - pad + 0.5) * cell, vmin + (c.y - pad + 0.5) * cell};
  }
  bool contains(const cv::Point& c) const { return c.x >= 0 && c.y >= 0 && c.x < cols && c.y < rows; }
};

// What the cloud shows of a plane, cell by cell (255 where true): where it was seen (a point on
// it, within the tolerance, whatever its normal: a noisy or an edge point is the plane seen all
// the same), and the footprint of what stands on it.
struct PlaneEvidence {
  cv::Mat seen, footprint;
};

// The plane's evidence. Points of `earlier` planes (larger ones found before) do not count as
// this plane seen. The footprint is the cells under the things whose lowest point comes within
// `standing_gap` of the plane. A thing is a set of points clear of the plane that touch in 3D
// (26-connected voxels of a grid cell's edge), so that an arm or a shelf hanging over a box
// standing on the plane is a thing of its own: it hides the plane rather than standing on it.
PlaneEvidence evidenceOf(const PointCloud& cloud, const std::vector<char>& earlier, const PlaneGrid& grid,
                         double tolerance, double standing_gap) {
  PlaneEvidence evidence{cv::Mat::zeros(grid.rows, grid.cols, CV_8U), cv::Mat::zeros(grid.rows, grid.cols, CV_8U)};
  struct Voxel {
    cv::Point cell;
    int level;
    int thing = -1;
  };
  std::vector<Voxel> voxels;
  VoxelHash index(4096);  // voxel key -> into voxels (slots count up as voxels are added)
  const auto key = [&](const cv::Point& c, int level) {  // of a cell of the grid, at a level >= 0
    return (static_cast<std::uint64_t>(level) * grid.rows + c.y) * grid.cols + c.x;
  };
  for (const Eigen::Vector3f& point : cloud.points) {
    if (!point.allFinite()) continue;
    const Eigen::Vector3d d = point.cast<double>() - grid.plane.centroid;
    const double h = grid.plane.normal.dot(d);
    if (h < -tolerance) continue;
    const cv::Point cell = grid.cellOf({grid.plane.u.dot(d), grid.plane.v.dot(d)});
    if (!grid.contains(cell)) continue;
    if (h <= tolerance) {
      if (!earlier[static_cast<std::size_t>(&point - cloud.points.data())]) evidence.seen.at<std::uint8_t>(cell) = 255;
      continue;
    }
    const int level = static_cast<int>(h / grid.cell);
    if (index.insert(key(cell, level)) == voxels.size()) voxels.push_back({cell, level});
  }
  // Things by flood fill; a thing stands on the plane when its lowest voxel is within the gap.
  std::vector<char> standing;
  std::vector<std::size_t> queue;
  for (std::size_t seed = 0; seed < voxels.size(); ++seed) {
    if (voxels[seed].thing >= 0) continue;
    const int thing = static_cast<int>(standing.size());
    int lowest = voxels[seed].level;
    voxels[seed].thing = thing;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const Voxel v = voxels[queue.back()];
      queue.pop_back();
      lowest = std::min(lowest, v.level);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const cv::Point c = v.cell + cv::Point(dx, dy);
            if (!grid.contains(c) || v.level + dz < 0) continue;
            const std::uint32_t n = index.slot(key(c, v.level + dz));
            if (n == VoxelHash::kAbsent || voxels[n].thing >= 0) continue;
            voxels[n].thing = thing;
            queue.push_back(n);
          }
    }
    standing.push_back(lowest * grid.cell <= standing_gap);
  }
  for (const Voxel& v : voxels)
    if (standing[static_cast<std::size_t>(v.thing)]) evidence.footprint.at<std::uint8_t>(v.cell) = 255;
  return evidence;
}

// A region's observed support as pieces without holes, each cell of one in `label` (k + 1 for
// outlines[k]).
struct Pieces {
  cv::Mat label;
  std::vector<std::vector<cv::Point>> outlines;
};

// Cuts `mask` open where it encloses a hole reaching more than `reach` cells from it: along the
// column of cells through the hole's middle (the plane's minor axis, where a region is
// narrowest), from the hole to the outside on the shorter side, so that the hole lies on the
// outline of the pieces beside the cut. Returns whether it cut.
bool cutOpenHoles(cv::Mat& mask, double reach) {
  const cv::Mat background = mask == 0;
  cv::Mat labels, stats, centroids, distance;
  const int n = cv::connectedComponentsWithStats(background, labels, stats, centroids, 4, CV_32S);
  cv::distanceTransform(background, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  std::vector<float> deepest(static_cast<std::size_t>(n), 0.0f);
  std::vector<char> outside(static_cast<std::size_t>(n), 0);  // reaches the grid's border
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      const int l = labels.at<int>(r, c);
      if (l == 0) continue;
      deepest[l] = std::max(deepest[l], distance.at<float>(r, c));
      if (r == 0 || c == 0 || r + 1 == mask.rows || c + 1 == mask.cols) outside[l] = 1;
    }
  bool cut = false;
  for (int l = 1; l < n; ++l) {
    if (outside[l] || deepest[l] <= reach) continue;
    const int left = stats.at<int>(l, cv::CC_STAT_LEFT), width = stats.at<int>(l, cv::CC_STAT_WIDTH);
    const int top = stats.at<int>(l, cv::CC_STAT_TOP), height = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    // The middle column, or the nearest that holds some of the hole (it may be U-shaped).
    const auto rowsOfHole = [&](int x, int& first, int& last) {
      first = -1;
      for (int r = top; r < top + height; ++r)
        if (labels.at<int>(r, x) == l) last = r, first = first < 0 ? r : first;
      return first >= 0;
    };
    int x = left + width / 2, first = -1, last = -1;
    for (int d = 0; d < width && !rowsOfHole(x, first, last); ++d)
      x = left + width / 2 + (d % 2 ? -(d + 1) / 2 : (d + 1) / 2);
    if (first < 0) continue;
    int up = first - 1, down = last + 1;
    while (up >= 0 && mask.at<std::uint8_t>(up, x)) --up;
    while (down < mask.rows && mask.at<std::uint8_t>(down, x)) ++down;
    if (first - up <= down - last)
      mask.col(x).rowRange(up + 1, first).setTo(0);
    else
      mask.col(x).rowRange(last + 1, down).setTo(0);
    cut = true;
  }
  return cut;
}

// The observed support of region `c` (contours[c], the outline of the plane's points, closed over
// small gaps, in `region`): its cells where the plane was seen and, within its convex hull, the
// footprints of what stands on it. Not the shadows inside its outline, which no view saw: a
// polygon has no holes, so the region is cut open to each hole. A hole every cell of which lies
// within `reach` cells of the plane seen around it is kept, as the gaps of missing readings are
// bridged (the unknown obstacle still covers the space over it).
Pieces observedPieces(const cv::Mat& region, const std::vector<std::vector<cv::Point>>& contours, std::size_t c,
                      const PlaneEvidence& evidence, double reach) {
  cv::Mat mask = cv::Mat::zeros(region.size(), CV_8U);
  cv::drawContours(mask, contours, static_cast<int>(c), cv::Scalar(255), cv::FILLED);
  mask &= region | evidence.seen;
  std::vector<cv::Point> hull;
  cv::convexHull(contours[c], hull);
  cv::Mat in_hull = cv::Mat::zeros(region.size(), CV_8U);
  cv::fillConvexPoly(in_hull, hull, cv::Scalar(255));
  mask |= evidence.footprint & in_hull;
  // A cut may join a hole to another one rather than to the outside: cut again.
  for (int round = 0; round < 16 && cutOpenHoles(mask, reach); ++round) {
  }
  Pieces pieces;
  cv::findContours(mask, pieces.outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  pieces.label = cv::Mat::zeros(region.size(), CV_32S);
  for (std::size_t k = 0; k < pieces.outlines.size(); ++k)
    cv::drawContours(pieces.label, pieces.outlines, static_cast<int>(k), cv::Scalar(static_cast<int>(k) + 1),
                     cv::FILLED);
  return pieces;
}

}  // namespace

std::vector<FoundSurface> findSupportSurfaces(const PointCloud& cloud, const Eigen::Vector3d& up_in,
                                              const SupportSurfaceOptions& o) {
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
        if (!taken[i] &&
            std::abs(plane.normal.dot(cloud.points[i].cast<double>() - plane.centroid)) <= o.plane_tolerance)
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
    const std::vector<char> earlier = taken;  // the points of the planes found before this one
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
    // The pad holds the closing's reach.
    const int pad = o.close_cells + 2;
    const PlaneGrid grid{plane,
                         umin,
                         vmin,
                         o.cell,
                         pad,
                         static_cast<int>((umax - umin) / o.cell) + 1 + 2 * pad,
                         static_cast<int>((vmax - vmin) / o.cell) + 1 + 2 * pad};
    const int rows = grid.rows, cols = grid.cols;
    const auto cellOf = [&](const Eigen::Vector2d& p) { return grid.cellOf(p); };
    const auto uvOf = [&](const cv::Point& c) { return grid.uvOf(c); };
    cv::Mat occupancy = cv::Mat::zeros(rows, cols, CV_8U);
    for (const Eigen::Vector2d& p : uv) occupancy.at<std::uint8_t>(cellOf(p)) = 255;
    if (o.close_cells > 0) {
      const cv::Mat kernel =
          cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * o.close_cells + 1, 2 * o.close_cells + 1));
      cv::morphologyEx(occupancy, occupancy, cv::MORPH_CLOSE, kernel);
    }
    // One-cell spurs (stray points, a row of cells through a gap in a wall) are not surface.
    cv::morphologyEx(occupancy, occupancy, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(occupancy, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::Mat region = cv::Mat::zeros(rows, cols, CV_32S);
    for (std::size_t c = 0; c < contours.size(); ++c)
      cv::drawContours(region, contours, static_cast<int>(c), cv::Scalar(static_cast<int>(c) + 1), cv::FILLED);
    std::vector<std::vector<std::size_t>> members(contours.size());  // positions in inliers
    for (std::size_t k = 0; k < inliers.size(); ++k) {
      const int r = region.at<int>(cellOf(uv[k]));
      if (r > 0) members[r - 1].push_back(k);
    }
    std::optional<PlaneEvidence> evidence;  // of this plane, once a region needs it
    for (std::size_t c = 0; c < contours.size(); ++c) {
      if (members[c].size() < min_points) continue;
      if (!evidence) evidence = evidenceOf(cloud, earlier, grid, o.plane_tolerance, o.standing_gap);
      const Pieces pieces = observedPieces(occupancy, contours, c, *evidence, o.unseen_reach / o.cell);
      std::vector<std::vector<std::size_t>> piece_members(pieces.outlines.size());
      for (std::size_t k : members[c]) {
        const int piece = pieces.label.at<int>(cellOf(uv[k]));
        if (piece > 0) piece_members[piece - 1].push_back(inliers[k]);
      }
      for (std::size_t p = 0; p < pieces.outlines.size(); ++p) {
        if (piece_members[p].size() < min_points) continue;
        const std::vector<cv::Point>& outline = pieces.outlines[p];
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
        s.inliers = std::move(piece_members[p]);
        const PlaneFit own = fitPlane(cloud, s.inliers, up);
        if (own.normal.dot(up) < cos_tilt) continue;  // a sloped patch, not a support
        double ss = 0;
        for (std::size_t i : s.inliers)
          ss += std::pow(own.normal.dot(cloud.points[i].cast<double>() - own.centroid), 2);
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
  }
  std::sort(found.begin(), found.end(),
            [](const FoundSurface& a, const FoundSurface& b) { return a.surface.area_m2 > b.surface.area_m2; });
  for (std::size_t i = 0; i < found.size(); ++i) found[i].surface.id = "surface_" + std::to_string(i);
  return found;
}

Eigen::Vector3d dominantPlaneNormal(const PointCloud& cloud, const Eigen::Vector3f& viewpoint,
                                    double distance_threshold, std::size_t* inliers) {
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
