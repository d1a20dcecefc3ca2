#pragma once
// The cloud steps before segmentation: depth image to points, normals, moving to the robot's
// frame, fusing frames on a voxel grid, removing outliers, cropping to the cell, clustering.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/pose.h"
#include "perception/camera.h"
#include "perception/point_cloud.h"

namespace cellplan::perception {

// Depth image (row-major, camera units) to an organised cloud in the camera frame; readings of 0
// or outside the camera's depth range become NaN points.
PointCloud depthToCloud(const std::vector<std::uint16_t>& depth, const CameraIntrinsics& camera);

// The pinhole camera an organised cloud in its camera frame was taken with, by least squares of
// its pixels against its rays (a PCD does not store its intrinsics); nullopt when the cloud is not
// organised or too sparse to tell.
std::optional<CameraIntrinsics> intrinsicsOf(const PointCloud& cloud);

// Every `step`-th pixel of every `step`-th row: an organised cloud at a lower resolution.
PointCloud subsampleOrganised(const PointCloud& cloud, int step);

// Normals of an organised cloud from its pixel grid (no search tree: this is what makes one frame
// fast): the points box-filtered over `smoothing` pixels, the normal from the smoothed neighbours
// half that far either side; pixels across a depth jump of more than `max_depth_change` times
// their range per pixel get NaN. Normals face the camera at the origin, so call it before moving
// the cloud out of the camera frame.
void organisedNormals(PointCloud& cloud, float smoothing = 5.0f, float max_depth_change = 0.02f);

// Normals of any cloud from its k nearest neighbours (PCL), facing `viewpoint`.
void searchNormals(PointCloud& cloud, const Eigen::Vector3f& viewpoint, int k = 16);

void transformCloud(PointCloud& cloud, const geometry::Pose& T_target_source);

// Averages points (and normals) per cubic voxel of edge `leaf`, NaN points dropped; `counts`
// receives the points each voxel holds. The frames of a dataset fused into one cloud.
PointCloud voxelFilter(const std::vector<const PointCloud*>& clouds, float leaf,
                       std::vector<std::uint32_t>* counts = nullptr);

// Statistical outlier removal on a cloud voxel-filtered at `leaf`: drops the points whose mean
// distance to their k nearest neighbours is more than `stddev` deviations above the cloud's mean
// (PCL's StatisticalOutlierRemoval), the neighbours sought within two voxels and those not found
// there counted at two and a half: a point so sparse is far above the mean either way. Several
// times faster than PCL's tree search on a frame; the decisions differ from PCL's on 0.07-0.96 %
// of the points of real and rendered frames (test_perception: OutlierRemoval).
// k is at most kMaxOutlierNeighbours (InputError otherwise).
constexpr int kMaxOutlierNeighbours = 16;
PointCloud removeOutliers(const PointCloud& cloud, float leaf, int k = 12, double stddev = 2.0);
PointCloud cropCloud(const PointCloud& cloud, const Eigen::AlignedBox3f& box);

// Euclidean clusters (PCL's EuclideanClusterExtraction, the same clusters): the finite points
// cloud.points[index[k]] split where no chain of points nearer than `tolerance` joins them. The
// clusters of at least `min_points`, largest first (equal ones by their first point), each as
// cloud indices in the order of `index`.
std::vector<std::vector<std::size_t>> euclideanClusters(const PointCloud& cloud, const std::vector<std::size_t>& index,
                                                        double tolerance, int min_points);

}  // namespace cellplan::perception
