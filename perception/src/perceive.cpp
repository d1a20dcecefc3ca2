#include "perception/perceive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "../module/perception_module.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/mesh_io.h"
#include "perception/cloud_ops.h"
#include "perception/objects.h"
#include "perception/occupancy.h"

namespace cellplan::perception {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The HiroNX's workspace with a margin, in WAIST: what a posed dataset is cropped to unless told
// otherwise (the floor, the room's walls and the operator are not the planner's business).
Eigen::AlignedBox3f defaultWorkspace() {
  return {Eigen::Vector3f(-0.6f, -1.2f, -0.6f), Eigen::Vector3f(1.5f, 1.2f, 1.0f)};
}

std::string vectorText(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// One organised frame as a view of the cell: its points (in the output frame), where it was taken
// from, its pinhole camera, and its field: the pixels of its image that watch the cell. A pixel
// without a reading is a ray that came back with nothing, and the space along it stays unknown,
// when readings surround it; but a region of such pixels that reaches the image's border is no
// view at all: the image was cut there (a recording's mask or crop: mOSD keeps only its table),
// as if the camera's field ended at the region. What lies beyond is unwatched, not unknown (and
// said so in the notes, with its volume). c0..c1, r0..r1: the window of columns and rows that
// holds every watching pixel; masked: the cut pixels.
struct FrameView {
  const PointCloud* cloud;
  geometry::Pose T_camera_out;
  CameraIntrinsics camera;
  int c0 = 0, c1 = 0, r0 = 0, r1 = 0;
  std::vector<char> masked;
  std::vector<std::uint32_t> masked_sum;  // summed-area table of masked, (width + 1) x (height + 1)
  // How many masked pixels the rectangle of columns [ca, cb] and rows [ra, rb] holds.
  std::uint32_t maskedIn(int ca, int cb, int ra, int rb) const {
    const std::size_t w = static_cast<std::size_t>(camera.width) + 1;
    const auto at = [&](int r, int c) {
      return masked_sum[static_cast<std::size_t>(r) * w + static_cast<std::size_t>(c)];
    };
    return at(rb + 1, cb + 1) - at(ra, cb + 1) - at(rb + 1, ca) + at(ra, ca);
  }
};

// The field of an organised frame's image: its cut pixels (those without a reading joined to the
// border by others without one, 4-connected) and the window of the rest; false when no pixel
// holds a reading.
bool fieldOf(const PointCloud& frame, FrameView& v) {
  const int w = frame.width, h = frame.height;
  const auto empty = [&](int r, int c) { return !frame.points[static_cast<std::size_t>(r) * w + c].allFinite(); };
  v.masked.assign(static_cast<std::size_t>(w) * h, 0);
  std::vector<std::pair<int, int>> todo;
  const auto visit = [&](int r, int c) {
    if (r < 0 || c < 0 || r >= h || c >= w || v.masked[static_cast<std::size_t>(r) * w + c] || !empty(r, c)) return;
    v.masked[static_cast<std::size_t>(r) * w + c] = 1;
    todo.emplace_back(r, c);
  };
  for (int c = 0; c < w; ++c) visit(0, c), visit(h - 1, c);
  for (int r = 0; r < h; ++r) visit(r, 0), visit(r, w - 1);
  while (!todo.empty()) {
    const auto [r, c] = todo.back();
    todo.pop_back();
    visit(r - 1, c), visit(r + 1, c), visit(r, c - 1), visit(r, c + 1);
  }
  v.c0 = w, v.c1 = -1, v.r0 = h, v.r1 = -1;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      if (v.masked[static_cast<std::size_t>(r) * w + c]) continue;
      v.c0 = std::min(v.c0, c), v.c1 = std::max(v.c1, c), v.r0 = std::min(v.r0, r), v.r1 = std::max(v.r1, r);
    }
  v.masked_sum.assign(static_cast<std::size_t>(w + 1) * (h + 1), 0);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r + 1) * (w + 1) + (c + 1);
      v.masked_sum[i] = v.masked[static_cast<std::size_t>(r) * w + c] + v.masked_sum[i - 1] +
                        v.masked_sum[i - (w + 1)] - v.masked_sum[i - (w + 1) - 1];
    }
  return v.c1 >= 0;
}

// The pixel of view v that p falls in (its index in the organised frame), or kNoPixel when p is
// behind the camera or outside its image (a plain index, not an optional: this runs for every
// unknown voxel a block leaves undecided).
constexpr std::size_t kNoPixel = ~std::size_t{0};
std::size_t pixelOf(const FrameView& v, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = v.T_camera_out * p;
  if (q.z() <= 0) return kNoPixel;
  const Eigen::Vector2d px = v.camera.project(q);
  // Rounded half away from zero (as std::lround, a library call), pixel c > 0 takes [c - 0.5,
  // c + 0.5) and pixel 0 (-0.5, 0.5), so the window takes (c0 - 0.5, c1 + 0.5). NaN is outside.
  if (!(px.x() > v.c0 - 0.5 && px.y() > v.r0 - 0.5 && px.x() < v.c1 + 0.5 && px.y() < v.r1 + 0.5)) return kNoPixel;
  const auto rounded = [](double a) {  // a > -0.5; a - its truncation is exact
    const long t = static_cast<long>(a);
    return t + (a - static_cast<double>(t) >= 0.5);
  };
  const std::size_t pixel =
      static_cast<std::size_t>(rounded(px.y())) * v.camera.width + static_cast<std::size_t>(rounded(px.x()));
  return v.masked[pixel] ? kNoPixel : pixel;
}

// How much of a box view v's image field holds (the points pixelOf finds a pixel for): all of it
// when its eight corners are in the field and no pixel of the rectangle around their images is
// masked (the box's image lies in the hull of its corners'); none when they all lie beyond one of
// the window's bounding planes (behind the camera, or past an edge of the window); else some.
Holds fieldHolds(const FrameView& v, const Eigen::AlignedBox3d& box) {
  const CameraIntrinsics& k = v.camera;
  bool all_in = true;
  int beyond[5] = {0, 0, 0, 0, 0};
  int ca = v.camera.width, cb = -1, ra = v.camera.height, rb = -1;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    const std::size_t pixel = pixelOf(v, p);
    all_in = all_in && pixel != kNoPixel;
    if (pixel != kNoPixel) {
      const int row = static_cast<int>(pixel / v.camera.width), col = static_cast<int>(pixel % v.camera.width);
      ca = std::min(ca, col), cb = std::max(cb, col), ra = std::min(ra, row), rb = std::max(rb, row);
    }
    // In the field: z > 0 and each pixel coordinate rounds into the window, c0 - 0.5 < u < c1 +
    // 0.5 with u = cx + fx x / z (so fx x + (cx - c0 + 0.5) z > 0 for z > 0), and so for v.
    const Eigen::Vector3d q = v.T_camera_out * p;
    beyond[0] += q.z() <= 0;
    beyond[1] += k.fx * q.x() + (k.cx - v.c0 + 0.5) * q.z() <= 0;
    beyond[2] += (v.c1 + 0.5 - k.cx) * q.z() - k.fx * q.x() <= 0;
    beyond[3] += k.fy * q.y() + (k.cy - v.r0 + 0.5) * q.z() <= 0;
    beyond[4] += (v.r1 + 0.5 - k.cy) * q.z() - k.fy * q.y() <= 0;
  }
  if (all_in) return v.maskedIn(ca, cb, ra, rb) == 0 ? Holds::All : Holds::Some;
  return std::find(std::begin(beyond), std::end(beyond), 8) != std::end(beyond) ? Holds::None : Holds::Some;
}

// Where view v saw along the ray through p: (p's range, the reading's range), or nothing when p
// is out of its image or it has no reading there.
std::optional<std::pair<double, double>> rangesAlong(const FrameView& v, const Eigen::Vector3d& p) {
  const std::size_t pixel = pixelOf(v, p);
  if (pixel == kNoPixel) return std::nullopt;
  const Eigen::Vector3f& reading = v.cloud->points[pixel];
  if (!reading.allFinite()) return std::nullopt;
  return std::pair{(v.T_camera_out * p).norm(), (v.T_camera_out * reading.cast<double>()).norm()};
}

bool seenFreeInSomeView(const std::vector<FrameView>& views, const Eigen::Vector3d& p, double tolerance) {
  for (const FrameView& v : views) {
    const auto ranges = rangesAlong(v, p);
    if (ranges && ranges->second > ranges->first + tolerance) return true;
  }
  return false;
}

// Whether two unposed organised frames are views of one scene from one camera, as frames without
// a pose must be to be fused: of the pixels with a reading in both, at least 80 % agree within
// the sensor's noise (Kinect v1: 3 sigma = 4.3e-3 z^2 m, and 1 cm for a voxel's worth of
// calibration and edges), and the two see mostly the same pixels (half of the fewer readings
// or more in both). A person's hand passing, a mixed pixel at every edge, stays well under the
// 20 % left; another table, another camera, moved objects do not. Empty: they are; else why not.
std::string differentScene(const PointCloud& a, const PointCloud& b) {
  if (a.width != b.width || a.height != b.height) return "their images differ in size";
  std::size_t both = 0, agree = 0, valid_a = 0, valid_b = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool in_a = a.points[i].allFinite(), in_b = b.points[i].allFinite();
    valid_a += in_a, valid_b += in_b;
    if (!in_a || !in_b) continue;
    ++both;
    const double z = a.points[i].z(), tolerance = 0.01 + 4.3e-3 * z * z;
    agree += std::abs(static_cast<double>(b.points[i].z()) - z) <= tolerance;
  }
  std::ostringstream why;
  why.precision(0);
  if (2 * both < std::min(valid_a, valid_b)) {
    why << std::fixed << "only " << 100.0 * static_cast<double>(both) / static_cast<double>(std::min(valid_a, valid_b))
        << " % of their readings are at pixels both have";
  } else if (5 * agree < 4 * both) {
    why << std::fixed << "only " << 100.0 * static_cast<double>(agree) / static_cast<double>(both)
        << " % of the pixels both read agree in depth";
  }
  return why.str();
}

Eigen::AlignedBox3d boundsOf(const PointCloud& cloud) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : cloud.points)
    if (p.allFinite()) box.extend(p.cast<double>());
  return box;
}

void writePly(const fs::path& file, const PointCloud& cloud) {
  std::ostringstream header;
  const bool normals = cloud.hasNormals();
  header << "ply\nformat binary_little_endian 1.0\nelement vertex " << cloud.size()
         << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) header << "property float nx\nproperty float ny\nproperty float nz\n";
  header << "end_header\n";
  std::string data = header.str();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    data.append(reinterpret_cast<const char*>(cloud.points[i].data()), 3 * sizeof(float));
    if (normals) data.append(reinterpret_cast<const char*>(cloud.normals[i].data()), 3 * sizeof(float));
  }
  geometry::writeFileAtomically(file, data);
}

}  // namespace

PerceivedCell perceiveInModule(const Dataset& dataset, const PerceptionOptions& options, const Progress& progress) {
  PerceivedCell cell;
  PerceptionStats& stats = cell.stats;
  const bool posed = dataset.posed();
  const std::size_t n = dataset.frames.size();
  stats.frames = n;

  // Frames: read, normals in the camera frame (organised ones from their pixel grid), into WAIST,
  // the readings on the robot's own links set apart from the cell's.
  auto t = Clock::now();
  const DatasetRobotFilter robot_filter(dataset, options.robot_filter);  // bad joint states: refused before reading
  cell.notes.push_back(robot_filter.note());
  std::vector<PointCloud> frames;       // as read: what each view saw, the robot too (it stops rays as anything does)
  std::vector<PointCloud> cell_points;  // of each frame, the readings off the robot: what is fused
  frames.reserve(n);
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  const std::optional<Eigen::AlignedBox3f> crop = options.crop ? options.crop
                                                  : posed      ? std::optional(defaultWorkspace())
                                                               : std::nullopt;
  const std::optional<Eigen::AlignedBox3d> workspace = crop ? std::optional(crop->cast<double>()) : std::nullopt;
  // The map covers the workspace; without one (a lone cloud), what the first frame spans from its
  // camera, which is where every unposed frame is taken from.
  std::optional<OccupancyMap> occupancy;
  if (workspace) occupancy.emplace(*workspace, options.occupancy_resolution);
  for (std::size_t i = 0; i < n; ++i) {
    if (progress) progress("reading frames", i, n);
    PointCloud frame = readFrame(dataset, i);
    if (options.pixel_step > 1) frame = subsampleOrganised(frame, options.pixel_step);
    stats.points_in += frame.validCount();
    // Frames without a pose are fused as one view: they must be of one scene, from one place.
    if (!posed && i > 0 && frame.organised() && frames.front().organised()) {
      const std::string why = differentScene(frames.front(), frame);
      if (!why.empty())
        throw geometry::InputError(dataset.source.string() + ": " + dataset.frames[i].file.filename().string() +
                                   " is not a view of the scene of " + dataset.frames[0].file.filename().string() +
                                   " (" + why +
                                   "); frames without a camera pose are fused as one view of one "
                                   "scene: give each recording on its own, or the frames' poses (poses.txt)");
    }
    if (frame.organised()) organisedNormals(frame);
    const Eigen::Vector3d camera =
        posed ? Eigen::Vector3d(dataset.frames[i].camera_pose->translation()) : Eigen::Vector3d::Zero();
    if (posed) transformCloud(frame, *dataset.frames[i].camera_pose);
    viewpoint += camera;
    // The cell is what lies in the workspace (the crop) and off the robot. Cropped first, before
    // the fusion's work: a real room's floor and walls can be most of a frame.
    const auto t_robot = Clock::now();
    cell_points.push_back(robot_filter.cellPoints(crop ? cropCloud(frame, *crop) : frame, i, stats.points_robot));
    stats.seconds_robot_filter += since(t_robot);
    // Every reading frees the space up to it, the robot's and the room's too; only the cell's
    // occupy theirs.
    const auto t_map = Clock::now();
    if (!occupancy) occupancy.emplace(boundsOf(frame).extend(camera), options.occupancy_resolution);
    occupancy->insertFrame(frame, cell_points.back(), camera);
    stats.seconds_occupancy += since(t_map);
    frames.push_back(std::move(frame));
  }
  viewpoint /= static_cast<double>(n);
  if (progress) progress("reading frames", n, n);
  stats.seconds_read = since(t) - stats.seconds_occupancy;

  t = Clock::now();
  if (progress) progress("fusing", 0, 1);
  std::vector<const PointCloud*> all;
  for (const PointCloud& f : cell_points) all.push_back(&f);
  PointCloud cloud = voxelFilter(all, options.voxel);
  cell_points.clear();
  stats.points_fused = cloud.size();
  if (options.remove_outliers && cloud.size() > 50) cloud = removeOutliers(cloud, options.voxel);
  if (!cloud.hasNormals()) searchNormals(cloud, viewpoint.cast<float>());
  stats.points_kept = cloud.size();
  stats.seconds_fuse = since(t);
  if (cloud.size() < 100)
    throw geometry::InputError(dataset.source.string() + ": only " + std::to_string(cloud.size()) +
                               " points left after filtering and the crop: nothing to reconstruct");

  t = Clock::now();
  if (progress) progress("support surfaces", 0, 1);
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (options.up) {
    up = options.up->normalized();
  } else if (!posed) {
    std::size_t on_plane = 0;
    up = dominantPlaneNormal(cloud, viewpoint.cast<float>(), options.surfaces.plane_tolerance, &on_plane);
    if (up.isZero())
      throw geometry::InputError(dataset.source.string() + ": no plane in the data to take 'up' from; give --up");
    cell.notes.push_back("no camera pose: 'up' " + vectorText(up) + " inferred from the dominant plane (" +
                         std::to_string(on_plane) + " of " + std::to_string(cloud.size()) +
                         " points); the scene is in the camera frame");
  }
  // The organised frames say where space was seen empty (the obstacles stage asks).
  std::vector<FrameView> views;
  for (std::size_t i = 0; i < n; ++i) {
    if (!frames[i].organised()) continue;
    const geometry::Pose T = posed ? *dataset.frames[i].camera_pose : geometry::Pose::Identity();
    std::optional<CameraIntrinsics> k;
    if (dataset.camera && dataset.layout != DatasetLayout::PcdFile && dataset.layout != DatasetLayout::PcdFolder) {
      // The frames were subsampled: pixel (step c, step r) is now (c, r).
      k = dataset.camera->intrinsics;
      const double step = std::max(1, options.pixel_step);
      k->fx /= step, k->fy /= step, k->cx /= step, k->cy /= step;
      k->width = frames[i].width, k->height = frames[i].height;
    }
    if (!k && !posed) k = intrinsicsOf(frames[i]);  // still in its camera's frame
    if (!k) {
      PointCloud in_camera = frames[i];
      transformCloud(in_camera, T.inverse());
      k = intrinsicsOf(in_camera);
    }
    if (!k) continue;
    FrameView view{&frames[i], T.inverse(), *k, 0, 0, 0, 0, {}, {}};
    if (fieldOf(frames[i], view)) views.push_back(std::move(view));
  }
  const double tolerance = options.surfaces.plane_tolerance;
  SupportSurfaceOptions surface_options = options.surfaces;
  surface_options.edge_allowance = options.voxel / 2.0;
  cell.surfaces = findSupportSurfaces(cloud, up, surface_options);
  // The largest support surface is what a cell's users call the table.
  if (!cell.surfaces.empty()) cell.surfaces.front().surface.id = "table";
  stats.seconds_surfaces = since(t);

  t = Clock::now();
  if (progress) progress("obstacles", 0, 1);
  geometry::Scene& scene = cell.scene;
  scene.frame = posed ? "WAIST" : "camera";
  scene.up = up;
  if (posed) scene.camera_pose = dataset.frames.front().camera_pose;
  for (const FoundSurface& s : cell.surfaces) scene.support_surfaces.push_back(s.surface);
  const FreeTest seen_free = [&](const Eigen::Vector3d& p) { return seenFreeInSomeView(views, p, tolerance); };
  const std::vector<std::vector<std::size_t>> clusters = offSurfaceClusters(cloud, cell.surfaces, options.obstacles);
  scene.obstacles = buildObstacles(cloud, cell.surfaces, clusters, up, viewpoint, options.obstacles,
                                   views.empty() ? FreeTest{} : seen_free);
  scene.objects = findObjects(cloud, cell.surfaces, clusters, up, options.objects);
  for (geometry::PerceivedObject& o : scene.objects) o.mesh_file = fs::path("objects") / (o.id + ".obj");
  frames.clear();
  const Eigen::AlignedBox3d region = workspace ? *workspace : boundsOf(cloud);
  // The robot's workspace is the crop: a posed dataset's default one, or the user's. A lone cloud
  // with no pose and no crop has no workspace to bound the unknown by (where the robot stands in
  // it is not known; `--robot-at auto` puts a virtual one there): it is counted, not an obstacle.
  if (options.unknown_as_obstacle && !workspace)
    cell.notes.push_back(
        "no camera pose and no --crop: the robot's workspace in the data is unknown, so the space no view "
        "observed is not made an obstacle");
  if (options.unknown_as_obstacle && workspace) {
    // The voxels just under a support surface (their centre within one and a half voxels below
    // its plane, and above it by half a voxel at most: the voxel the surface cuts) are the
    // surface's own solid, hidden by the surface itself and modelled by its slab: unknown there,
    // they would collide with every object set down on it.
    const double edge = occupancy->resolution();
    std::vector<geometry::SurfaceCover> covers;
    for (const geometry::SupportSurface& s : scene.support_surfaces) covers.emplace_back(s);
    const double band_low = -1.5 * edge, band_high = 0.5 * edge;  // of the height over a surface's plane
    // A point in the band covered by a surface is within the band's depth of the point of the
    // polygon under it: inside the polygon's box grown by that much.
    std::vector<Eigen::AlignedBox3d> reach_of_surface;
    for (const geometry::SupportSurface& s : scene.support_surfaces) {
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3d& q : s.polygon) box.extend(q);
      reach_of_surface.emplace_back(box.min().array() - 1.5 * edge, box.max().array() + 1.5 * edge);
    }
    VoxelRule under_a_surface;
    under_a_surface.block = [&](const Eigen::AlignedBox3d& centres) {
      for (std::size_t k = 0; k < covers.size(); ++k) {
        const geometry::SupportSurface& s = scene.support_surfaces[k];
        // The plane's height over the box's corners spans [centre - reach, centre + reach].
        const double mid = s.normal.dot(centres.center()) + s.offset;
        const double reach = 0.5 * s.normal.cwiseAbs().dot(centres.sizes());
        if (mid - reach <= band_high && mid + reach >= band_low && reach_of_surface[k].intersects(centres))
          return Holds::Some;
      }
      return Holds::None;
    };
    under_a_surface.voxel = [&](const Eigen::Vector3d& p) {
      for (std::size_t k = 0; k < covers.size(); ++k) {
        const geometry::SupportSurface& s = scene.support_surfaces[k];
        const double h = s.normal.dot(p) + s.offset;
        if (h <= band_high && h >= band_low && covers[k].covers(p)) return true;
      }
      return false;
    };
    // Nor is the space the robot filled while the cell was recorded unknown: nothing else was there.
    VoxelRule on_robot;
    on_robot.block = [&](const Eigen::AlignedBox3d&) { return robot_filter.runs() ? Holds::Some : Holds::None; };
    if (robot_filter.runs()) on_robot.voxel = robot_filter.robotVolume();
    // The obstacle is what the cameras watched and did not see: within some view's field, the
    // shadows behind things, the space behind what was seen, rays that came back with nothing.
    // Outside every field no camera was meant to watch (the robot's own side of the cell when the
    // camera faces it): reported, not an obstacle, since planning there cannot be helped by any
    // view of this recording; a cell whose robot moves there needs a camera that watches it.
    VoxelRule unwatched;
    unwatched.block = [&](const Eigen::AlignedBox3d& centres) {
      if (views.empty()) return Holds::None;
      bool in_none = true;
      for (const FrameView& v : views) {
        const Holds field = fieldHolds(v, centres);
        if (field == Holds::All) return Holds::None;
        in_none = in_none && field == Holds::None;
      }
      return in_none ? Holds::All : Holds::Some;
    };
    unwatched.voxel = [&](const Eigen::Vector3d& p) {
      return std::none_of(views.begin(), views.end(), [&](const FrameView& v) { return pixelOf(v, p) != kNoPixel; });
    };
    const UnknownSpace space = occupancy->unknownSpace(region, {under_a_surface, on_robot, unwatched});
    const std::vector<Eigen::AlignedBox3d>& unknown = space.boxes;
    if (const std::size_t outside = space.left_out[2]; outside > 0) {
      std::ostringstream note;
      note.precision(3);
      note << std::fixed << "unknown space outside every view's field (" << outside * std::pow(edge, 3)
           << " m3 of the workspace, past its image's edges or where the image was cut: regions without readings "
              "that reach its border) is not an obstacle: no camera watched it";
      cell.notes.push_back(note.str());
    }
    stats.unknown_boxes = unknown.size();
    stats.occupancy = space.counts;
    if (!unknown.empty()) scene.obstacles.push_back(geometry::unknownObstacle(unknown));
  } else {
    stats.occupancy = occupancy->count(region);
  }
  for (geometry::Obstacle& o : scene.obstacles) o.mesh_file = fs::path("meshes") / (o.id + ".obj");
  scene.environment_mesh = "environment.obj";
  stats.seconds_obstacles = since(t);
  if (progress) progress("obstacles", 1, 1);
  cell.cloud = std::move(cloud);
  cell.occupancy = std::make_shared<const OccupancyMap>(std::move(*occupancy));
  return cell;
}

void writePerceivedCellInModule(const PerceivedCell& cell, const fs::path& dir) {
  const fs::path tmp = geometry::temporarySibling(dir);
  std::error_code ec;
  try {
    fs::create_directories(tmp / "meshes");
    if (!cell.scene.objects.empty()) fs::create_directories(tmp / "objects");
    for (const geometry::PerceivedObject& o : cell.scene.objects) geometry::saveMesh(tmp / o.mesh_file, *o.mesh);
    geometry::TriangleMesh environment;
    for (const geometry::Obstacle& o : cell.scene.obstacles) {
      geometry::saveMesh(tmp / o.mesh_file, *o.mesh);
      geometry::appendMesh(environment, *o.mesh);
    }
    if (!environment.empty()) geometry::saveMesh(tmp / cell.scene.environment_mesh, environment);
    writePly(tmp / "cloud.ply", cell.cloud);
    cell.occupancy->writeOcTree(tmp / "occupancy.bt");
    const PerceptionStats& s = cell.stats;
    nlohmann::json stats = {{"frames", s.frames},
                            {"points_in", s.points_in},
                            {"points_fused", s.points_fused},
                            {"points_kept", s.points_kept},
                            {"points_robot", s.points_robot},
                            {"cloud", "cloud.ply"},
                            {"occupancy",
                             {{"map", "occupancy.bt"},
                              {"resolution", cell.occupancy->resolution()},
                              {"free_voxels", s.occupancy.free},
                              {"occupied_voxels", s.occupancy.occupied},
                              {"unknown_voxels", s.occupancy.unknown},
                              {"unknown_boxes", s.unknown_boxes}}},
                            {"seconds",
                             {{"read", s.seconds_read},
                              {"robot_filter", s.seconds_robot_filter},
                              {"occupancy", s.seconds_occupancy},
                              {"fuse", s.seconds_fuse},
                              {"surfaces", s.seconds_surfaces},
                              {"obstacles", s.seconds_obstacles}}},
                            {"notes", cell.notes}};
    geometry::Scene scene = cell.scene;
    if (cell.scene.obstacles.empty()) scene.environment_mesh.clear();
    geometry::writeFileAtomically(tmp / "scene.json", geometry::sceneJson(scene, stats.dump()));
    geometry::replaceFolder(tmp, dir);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw geometry::InputError(dir.string() + ": cannot write the output (" + std::string(e.code().message()) + ")");
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace cellplan::perception
