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

// The grasps a choice looks at, at most `count`: spread over the whole list, best first, rather
// than its head. The best-scored grasps are often all of one face pair and one approach (an upright
// box's side grasps), which the robot may not reach there when other grasps it does.
std::vector<planning::Grasp> someGrasps(const planning::ObjectModel& object, const geometry::RobotModel& robot,
                                        std::size_t count) {
  const std::vector<planning::Grasp> all =
      planning::planGrasps(object, planning::handModel(robot, robot.arms().front())).grasps;
  if (all.size() <= count) return all;
  std::vector<planning::Grasp> some;
  for (std::size_t k = 0; k < count; ++k) some.push_back(all[k * all.size() / count]);
  return some;
}
// Where it stands: a spread of 64 (a choice ranks the objects; the planner then takes every grasp).
// On each free spot of a table (dozens of spots): a spread of 24.
constexpr std::size_t kGraspsWhereItStands = 64, kGraspsPerSpot = 24;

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
  // The perceived objects lose the surfaces that went with it: a top of its own, or, for what
  // stood on it, the support (such an object stays an obstacle, and is no longer a candidate).
  const auto gone = [&](const std::string& id) {
    return std::none_of(scene.support_surfaces.begin(), scene.support_surfaces.end(),
                        [&](const geometry::SupportSurface& s) { return s.id == id; });
  };
  for (geometry::PerceivedObject& o : scene.objects) std::erase_if(o.tops, gone);
  std::erase_if(scene.objects, [&](const geometry::PerceivedObject& o) { return gone(o.support); });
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
  reach.turn_chest = true;  // as the planner reaches
  for (const geometry::PerceivedObject* candidate : candidates) {
    std::string why;
    int reachable = 0;
    const auto on_it =
        std::find_if(scene.objects.begin(), scene.objects.end(), [&](const geometry::PerceivedObject& o) {
          return std::count(candidate->tops.begin(), candidate->tops.end(), o.support) > 0;
        });
    if (on_it != scene.objects.end()) {
      why = on_it->id + " stands on it";  // moved, it would carry that along unplanned
    } else
      try {
        const planning::ObjectModel model = objectModelOf(*candidate, options);
        const std::vector<planning::Grasp> grasps = someGrasps(model, *robot, kGraspsWhereItStands);
        if (grasps.empty()) {
          std::ostringstream s;
          s.precision(2);
          s << std::fixed << "no grasp fits the hand (its box is " << candidate->size.x() << " x "
            << candidate->size.y() << " x " << candidate->size.z() << " m)";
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
            s << std::fixed << "no arm reaches any of its " << grasps.size() << " grasps where it stands, at ("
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
  if (!best.object)
    throw TaskNotPossible("--object " + choice + ": no perceived object can be grasped (" + reasons.str() + ")");
  return best;
}

SpotChooser::SpotChooser(const geometry::Scene& scene, std::shared_ptr<const geometry::RobotModel> robot,
                         const planning::ObjectModel& object)
    : robot_(std::move(robot)), object_(object), world_(robot_, geometry::environmentOf(scene)) {
  const geometry::SupportSurface* table = scene.largestSurface();
  if (!table) throw TaskNotPossible("no support surface to put the object on");
  const planning::PlacementPlanner planner(object, planning::stablePoses(object), scene, world_);
  spots_ = planner.onSurface(*table);
  grasps_ = someGrasps(object, *robot_, kGraspsPerSpot);
  reach_.seed = robot_->defaultConfiguration();
  reach_.turn_chest = true;
}

bool SpotChooser::reached(const planning::Placement& spot, const std::string& arm) const {
  planning::GraspReachRequest reach = reach_;
  if (!arm.empty()) reach.arms = {arm};
  return !planning::reachableGrasps(world_, object_, grasps_, {spot}, reach).empty();
}

geometry::Pose SpotChooser::start() const {
  for (const planning::Placement& s : spots_)
    if (reached(s, "right")) return s.T_world_object;
  throw TaskNotPossible("the right hand reaches no free spot on the table for the object (" +
                        std::to_string(spots_.size()) + " free spots tried)");
}

geometry::Pose SpotChooser::target(const geometry::Pose& from) const {
  std::vector<std::pair<double, const planning::Placement*>> by_distance;
  for (const planning::Placement& s : spots_) {
    const double d = (s.T_world_object.translation() - from.translation()).head<2>().norm();
    if (d >= kTargetDistance) by_distance.emplace_back(d, &s);
  }
  std::sort(by_distance.begin(), by_distance.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [d, s] : by_distance)
    if (reached(*s, "")) return s->T_world_object;
  throw TaskNotPossible("no free spot some hand reaches 15 cm or more from where the object starts (" +
                        std::to_string(by_distance.size()) + " spots tried)");
}

}  // namespace cellplan::cell
