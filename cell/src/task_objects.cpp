#include "task_objects.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "cell/cell_stages.h"
#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "planning/grasp_planner.h"
#include "planning/grasp_reachability.h"
#include "planning/hand_model.h"
#include "planning/stable_poses.h"

namespace cellplan::cell {
namespace {

// The best grasps a choice looks at: the planner takes them all, a choice only asks whether the
// robot reaches some, and 16 of the best-scored are enough to say (and keep it to milliseconds).
constexpr std::size_t kGraspsToTry = 16;

std::vector<planning::Grasp> bestGrasps(const planning::ObjectModel& object, const geometry::RobotModel& robot) {
  std::vector<planning::Grasp> grasps = planning::planGrasps(object, planning::handModel(robot, robot.arms().front())).grasps;
  if (grasps.size() > kGraspsToTry) grasps.resize(kGraspsToTry);
  return grasps;
}

}  // namespace

int dropTheObject(geometry::Scene& scene, const planning::ObjectModel& object, const geometry::Pose& pose) {
  Eigen::AlignedBox3d box;
  for (const auto& v : object.hull.vertices) box.extend(pose * v);
  box.min() -= Eigen::Vector3d::Constant(0.02);
  box.max() += Eigen::Vector3d::Constant(0.02);
  const auto mostlyInside = [&](const std::vector<Eigen::Vector3d>& points) {
    Eigen::AlignedBox3d own;
    for (const auto& p : points) own.extend(p);
    const Eigen::AlignedBox3d common = own.intersection(box);
    // Flat things (a surface's polygon) are measured by area, in x and y.
    const auto measure = [](const Eigen::AlignedBox3d& b) {
      if (b.isEmpty()) return 0.0;
      const Eigen::Vector3d d = b.sizes().cwiseMax(1e-3);
      return d.x() * d.y() * d.z();
    };
    return measure(own) > 0 && measure(common) >= 0.5 * measure(own);
  };
  const std::size_t before = scene.obstacles.size() + scene.support_surfaces.size();
  std::erase_if(scene.obstacles,
                [&](const geometry::Obstacle& o) { return o.kind != "unknown" && mostlyInside(o.mesh->vertices); });
  for (geometry::Obstacle& o : scene.obstacles)
    if (o.kind == "unknown") o = geometry::withoutBox(o, box);
  std::erase_if(scene.support_surfaces, [&](const geometry::SupportSurface& s) { return mostlyInside(s.polygon); });
  return static_cast<int>(before - scene.obstacles.size() - scene.support_surfaces.size());
}

planning::ObjectModel objectModelOf(const geometry::PerceivedObject& object, const planning::ObjectOptions& options) {
  planning::ObjectOptions o = options;
  o.scale = 1.0;  // perceived in metres
  return planning::makeObject(object.id, *object.mesh, o);
}

ChosenObject chooseObject(const geometry::Scene& scene, const std::shared_ptr<const geometry::RobotModel>& robot,
                          const std::string& choice, const planning::ObjectOptions& options) {
  std::vector<const geometry::PerceivedObject*> candidates;
  if (choice == "auto") {
    for (const auto& o : scene.objects) candidates.push_back(&o);
    if (candidates.empty())
      throw TaskNotPossible("--object auto: no object was perceived standing on a support surface");
  } else {
    candidates.push_back(&scene.object(choice));  // InputError for an id not there
  }
  ChosenObject best;
  std::ostringstream reasons;
  planning::GraspReachRequest reach;
  reach.seed = robot->defaultConfiguration();
  for (const geometry::PerceivedObject* candidate : candidates) {
    std::string why;
    int reachable = 0;
    try {
      const planning::ObjectModel model = objectModelOf(*candidate, options);
      const std::vector<planning::Grasp> grasps = bestGrasps(model, *robot);
      if (grasps.empty()) {
        std::ostringstream s;
        s.precision(2);
        s << std::fixed << "no grasp fits the hand (its box is " << candidate->size.x() << " x " << candidate->size.y()
          << " x " << candidate->size.z() << " m)";
        why = s.str();
      } else {
        geometry::Scene without = scene;
        dropTheObject(without, model, candidate->pose);
        const geometry::CollisionWorld world(robot, geometry::environmentOf(without));
        planning::Placement here;
        here.surface = candidate->support;
        here.T_world_object = candidate->pose;
        reachable = static_cast<int>(planning::reachableGrasps(world, model, grasps, {here}, reach).size());
        if (reachable == 0) {
          std::ostringstream s;
          s.precision(2);
          s << std::fixed << "no arm reaches any of its " << grasps.size() << " best grasps where it stands, at ("
            << candidate->pose.translation().x() << ", " << candidate->pose.translation().y() << ", "
            << candidate->pose.translation().z() << ") in WAIST";
          why = s.str();
        }
      }
    } catch (const geometry::InputError& e) {
      why = e.what();
    }
    if (reachable == 0) {
      reasons << (reasons.tellp() > 0 ? "; " : "") << candidate->id << ": " << why;
      continue;
    }
    const double distance = candidate->pose.translation().norm();
    if (!best.object || reachable > best.reachable ||
        (reachable == best.reachable && distance < best.object->pose.translation().norm()))
      best = {candidate, reachable};
  }
  if (!best.object) throw TaskNotPossible("--object " + choice + ": no perceived object can be grasped (" + reasons.str() + ")");
  return best;
}

std::vector<Spot> freeSpots(const geometry::Scene& scene, const std::shared_ptr<const geometry::RobotModel>& robot,
                            const planning::ObjectModel& object) {
  const geometry::SupportSurface* table = scene.largestSurface();
  if (!table) throw TaskNotPossible("no support surface to put the object on");
  const geometry::CollisionWorld world(robot, geometry::environmentOf(scene));
  const planning::PlacementPlanner planner(object, planning::stablePoses(object), scene, world);
  std::vector<Spot> spots;
  for (planning::Placement& p : planner.onSurface(*table)) spots.push_back({std::move(p), {}});
  std::vector<planning::Placement> placements;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    spots[i].placement.id = static_cast<int>(i);
    placements.push_back(spots[i].placement);
  }
  planning::GraspReachRequest reach;
  reach.seed = robot->defaultConfiguration();
  std::vector<std::set<std::string>> arms(spots.size());
  for (const auto& r : planning::reachableGrasps(world, object, bestGrasps(object, *robot), placements, reach))
    arms[static_cast<std::size_t>(r.placement)].insert(r.arm);
  for (std::size_t i = 0; i < spots.size(); ++i) spots[i].arms.assign(arms[i].begin(), arms[i].end());
  return spots;
}

geometry::Pose chooseStart(const std::vector<Spot>& spots) {
  for (const Spot& s : spots)
    if (std::count(s.arms.begin(), s.arms.end(), "right")) return s.placement.T_world_object;
  throw TaskNotPossible("the right hand reaches no free spot on the table for the object");
}

geometry::Pose chooseTarget(const std::vector<Spot>& spots, const geometry::Pose& from) {
  const Spot* to = nullptr;
  double best = 0;
  for (const Spot& s : spots) {
    const double d = (s.placement.T_world_object.translation() - from.translation()).head<2>().norm();
    if (!s.arms.empty() && d >= 0.15 && (!to || d < best)) to = &s, best = d;
  }
  if (!to) throw TaskNotPossible("no free spot some hand reaches 15 cm or more from where the object starts");
  return to->placement.T_world_object;
}

}  // namespace cellplan::cell
