#include "planning/planning_io.h"

#include <nlohmann/json.hpp>

#include "geometry/file_io.h"

namespace cellplan::planning {
namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json pose(const geometry::Pose& T) {
  return {{"xyz", vec(T.translation())}, {"rpy", vec(geometry::rpyFromRotation(T.linear()))}};
}

json objectJson(const ObjectModel& object) {
  return {{"name", object.name},          {"volume_m3", object.mass.volume},
          {"mass_kg", object.mass.mass},  {"center_of_mass", vec(object.mass.center_of_mass)},
          {"extent", vec(object.extent)}, {"mass_from_hull", object.mass_from_hull},
          {"warnings", object.warnings}};
}

}  // namespace

void writeGrasps(const std::filesystem::path& file, const ObjectModel& object, const HandModel& hand,
                 const GraspSet& grasps, const std::vector<GraspPair>* pairs) {
  json j{{"format", "cellplan.grasps"},
         {"version", 1},
         {"frame", "object"},
         {"object", objectJson(object)},
         {"hand",
          {{"max_opening", hand.max_opening},
           {"pad_z", {hand.pad_z_min, hand.pad_z_max}},
           {"pad_x", {hand.pad_x_min, hand.pad_x_max}}}},
         {"note",
          "palm_pose is the TCP (z approach, y closing axis); each grasp also stands for its twin turned "
          "half a turn about the approach"},
         {"stats", {{"patch_pairs", grasps.patch_pairs}, {"candidates", grasps.candidates}}},
         {"grasps", json::array()}};
  for (const auto& g : grasps.grasps) {
    j["grasps"].push_back({{"id", g.id},
                           {"palm_pose", pose(g.T_object_tcp)},
                           {"width", g.width},
                           {"approach", vec(g.approach())},
                           {"pre_grasp_offset", g.pre_grasp_offset},
                           {"retreat_offset", g.retreat_offset},
                           {"contact_area_m2", g.contact_area},
                           {"com_distance", g.com_distance},
                           {"score", g.score}});
  }
  if (pairs) {
    j["pairs"] = json::array();
    for (const GraspPair& p : *pairs) {
      j["pairs"].push_back({{"id", p.id},
                            {"grasps",
                             {grasps.grasps[static_cast<std::size_t>(p.first)].id,
                              grasps.grasps[static_cast<std::size_t>(p.second)].id}},
                            {"distance", p.distance},
                            {"shares", {p.share_first, 1.0 - p.share_first}},
                            {"score", p.score}});
    }
  }
  geometry::writeFileAtomically(file, j.dump(1) + "\n");
}

void writePlacements(const std::filesystem::path& file, const ObjectModel& object, const PlacementReport& report) {
  json j{{"format", "cellplan.placements"},
         {"version", 1},
         {"object", objectJson(object)},
         {"stable_poses", json::array()},
         {"placements", json::array()}};
  for (const auto& s : report.stable_poses) {
    j["stable_poses"].push_back({{"id", s.id},
                                 {"face_normal", vec(s.face_normal)},
                                 {"margin_m", s.margin},
                                 {"tip_angle_deg", s.tip_angle * 180.0 / M_PI},
                                 {"less_stable", s.less_stable},
                                 {"pose", pose(s.T_support_object)}});
  }
  for (const auto& p : report.placements) {
    j["placements"].push_back({{"id", p.id},
                               {"surface", p.surface},
                               {"stable_pose", p.stable_pose},
                               {"yaw", p.yaw},
                               {"pose", pose(p.T_world_object)}});
  }
  if (!report.reachable.empty()) {
    j["reachable"] = json::array();
    for (const auto& r : report.reachable) {
      j["reachable"].push_back(
          {{"grasp", r.grasp},
           {"flipped", r.flipped},
           {"placement", r.placement},
           {"arm", r.arm},
           {"q_grasp", std::vector<double>(r.q_grasp.data(), r.q_grasp.data() + r.q_grasp.size())}});
    }
  }
  geometry::writeFileAtomically(file, j.dump(1) + "\n");
}

}  // namespace cellplan::planning
