#pragma once
// Grasps of an object by a two-finger parallel hand, from pairs of opposing faces.
//
// Each pair of planar patches whose outward normals oppose within the friction cone, at a distance
// the hand can open to, gives grasps: the patches' overlap seen along the closing axis is sampled
// for grasp centres, approach directions are sampled around the axis, and a grasp is kept when the
// finger pads touch enough of both patches and the hand, open and at the grasp, is free of the
// object. A grasp and the same grasp with the fingers swapped (turned half a turn about the
// approach) are one grasp: the planner keeps one, and whoever reaches for it tries both.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "planning/hand_model.h"
#include "planning/object_model.h"

namespace cellplan::planning {

struct Grasp {
  int id = 0;
  geometry::Pose T_object_tcp;    // the hand's TCP in the object frame: z approach, y closing axis
  double width = 0.0;             // m between the contact faces
  double pre_grasp_offset = 0.0;  // m back along the approach where the open hand starts
  double retreat_offset = 0.0;    // m along -approach after release
  double contact_area = 0.0;      // m^2 of each pad on the object (the smaller of the two)
  double com_distance = 0.0;      // m from the grasp centre to the centre of mass
  double score = 0.0;             // 0..1, higher is better
  Eigen::Vector3d approach() const { return T_object_tcp.linear().col(2); }
  // The same grasp with the fingers swapped.
  geometry::Pose flippedTcp() const;
};

// m within which each closed finger's pad comes to the object at a grasp's width: the executor's
// check of a closing hand allows 2 mm (execution/motion_check.h), the pads stand 1 mm off.
inline constexpr double kPadReach = 0.0015;

struct GraspRequest {
  double friction = 0.5;           // Coulomb coefficient: the cone's half-angle is atan(friction)
  int approach_samples = 12;       // directions around the closing axis
  double center_spacing = 0.01;    // m between grasp centres on a patch overlap
  double min_contact_area = 1e-4;  // m^2 per pad (1 cm^2)
  double clearance = 0.01;         // m the open fingers keep from the object on each side
  double pre_grasp_offset = 0.05;  // m
  double patch_angle = 0.15;       // rad: triangles this close in normal form one patch (tessellated curves)
  std::size_t max_grasps = 500;    // best-scored kept
};

struct GraspSet {
  std::vector<Grasp> grasps;  // best first
  int patch_pairs = 0;        // opposing patch pairs within the stroke
  int candidates = 0;         // hand poses tried
};

GraspSet planGrasps(const ObjectModel& object, const HandModel& hand, const GraspRequest& request = {});

}  // namespace cellplan::planning
