#include "object_commands.h"

#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "configuration_input.h"
#include "geometry/robot_loader.h"
#include "geometry/scene.h"
#include "planning/bimanual_grasps.h"
#include "planning/grasp_planner.h"
#include "planning/grasp_reachability.h"
#include "planning/placement_planner.h"
#include "planning/planning_io.h"

namespace cellplan::app {
namespace {

using namespace planning;

struct ObjectInput {
  std::string file;
  double scale = 1.0;
  std::optional<double> mass;  // none: from the mesh and the density
  std::string robot = defaultRobotPath();
  std::string out;
  bool both = false;  // grasps: the pairs for two hands too
};

void addObjectOptions(CLI::App& cmd, ObjectInput& o) {
  cmd.add_option("OBJECT", o.file, "Object mesh (STL, OBJ, PLY)")->required()->check(CLI::ExistingFile);
  cmd.add_option("--scale", o.scale, "Mesh units to metres (0.001 for millimetres)")
      ->capture_default_str()
      ->check(finiteNumberIn(1e-6, 1e3));
  cmd.add_option("--mass", o.mass, "Mass in kg (default: from the closed mesh at 700 kg/m^3)")
      ->check(finiteNumberIn(1e-4, 100));
  cmd.add_option("--robot", o.robot, "Robot description")->capture_default_str();
  cmd.add_option("-o,--output", o.out, "Write the JSON here")->check(outputFile());
}

ObjectModel load(const ObjectInput& o) {
  ObjectOptions options;
  options.scale = o.scale;
  options.mass = o.mass;
  ObjectModel object = loadObject(o.file, options);
  std::cout << "object " << object.name << ": " << std::fixed << std::setprecision(3) << object.extent.x() << " x "
            << object.extent.y() << " x " << object.extent.z() << " m, " << std::setprecision(1)
            << object.mass.volume * 1e6 << " cm^3, " << std::setprecision(3) << object.mass.mass
            << " kg, centre of mass [" << object.mass.center_of_mass.transpose() << "]\n";
  for (const auto& w : object.warnings) std::cout << "warning: " << w << "\n";
  return object;
}

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The pairs of grasps for both hands, printed: how many hands the object's mass needs (the robot's
// payload), and the best pairs with the weight on each hand.
std::vector<GraspPair> graspPairs(const geometry::RobotModel& robot, const ObjectModel& object, const HandModel& hand,
                                  GraspSet& set) {
  const auto& payload = robot.description().payload;
  const HandsRule rule = handsFor(Hands::kAny, object.mass.mass, payload);
  if (payload) {
    std::cout << "payload (" << robot.description().source.filename().string() << "): " << std::setprecision(2)
              << payload->arm_kg << " kg per arm, " << payload->both_kg << " kg with both; "
              << (rule.reason.empty() ? "one hand may carry it" : rule.reason) << "\n";
  } else {
    std::cout << "payload: the robot file gives none, so the mass decides nothing\n";
  }
  const GraspPairRequest request = graspPairRequest(robot, object);
  const auto start = std::chrono::steady_clock::now();
  const std::size_t one_hand = set.grasps.size();
  const std::vector<GraspPair> pairs =
      rule.too_heavy ? std::vector<GraspPair>{} : addGraspPairs(object, hand, {}, request, set.grasps);
  if (set.grasps.size() > one_hand)
    std::cout << set.grasps.size() - one_hand << " grasps far from the centre of mass added for the pairs (#"
              << one_hand << " on)\n";
  std::cout << pairs.size() << " pairs of grasps for both hands (centres at most " << std::setprecision(2)
            << request.max_distance << " m apart, the centre of mass between them), in " << std::setprecision(1)
            << msSince(start) << " ms\nbest pairs:\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, pairs.size()); ++i) {
    const GraspPair& p = pairs[i];
    std::cout << "  #" << p.id << " grasps #" << set.grasps[static_cast<std::size_t>(p.first)].id << " + #"
              << set.grasps[static_cast<std::size_t>(p.second)].id << ", score " << std::setprecision(2) << p.score
              << ", " << std::setprecision(3) << p.distance << " m apart, " << p.share_first * object.mass.mass << " + "
              << (1 - p.share_first) * object.mass.mass << " kg\n";
  }
  if (rule.too_heavy) std::cout << "no pair: " << rule.reason << "\n";
  return pairs;
}

int grasps(const ObjectInput& o) {
  const auto robot = geometry::loadRobot(o.robot);
  const ObjectModel object = load(o);
  const HandModel hand = handModel(*robot, robot->arms().front());
  const auto start = std::chrono::steady_clock::now();
  GraspSet set = planGrasps(object, hand);
  const double ms = msSince(start);
  std::cout << set.grasps.size() << " grasps from " << set.patch_pairs << " opposing face pairs, " << set.candidates
            << " hand poses tried, in " << std::setprecision(1) << ms << " ms (hand opens to " << std::setprecision(3)
            << hand.max_opening << " m)\n";
  std::map<long, int> by_width;
  for (const auto& g : set.grasps) ++by_width[std::lround(g.width * 1000)];
  for (const auto& [mm, n] : by_width) std::cout << "  width " << mm << " mm: " << n << " grasps\n";
  std::cout << "best:\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, set.grasps.size()); ++i) {
    const Grasp& g = set.grasps[i];
    std::cout << "  #" << g.id << " score " << std::setprecision(2) << g.score << ", width " << std::setprecision(3)
              << g.width << " m, approach [" << g.approach().transpose() << "], centre ["
              << g.T_object_tcp.translation().transpose() << "]\n";
  }
  std::vector<GraspPair> pairs;
  if (o.both) pairs = graspPairs(*robot, object, hand, set);
  if (!o.out.empty()) {
    writeGrasps(o.out, object, hand, set, o.both ? &pairs : nullptr);
    std::cout << "written to " << o.out << "\n";
  }
  return set.grasps.empty() || (o.both && pairs.empty()) ? 1 : 0;
}

struct PlacementInput {
  std::string scene = defaultCellScenePath();
  std::string target;
};

int placements(const ObjectInput& o, const PlacementInput& p) {
  const auto robot = geometry::loadRobot(o.robot);
  const ObjectModel object = load(o);
  const geometry::Scene scene = geometry::readScene(p.scene);
  const geometry::CollisionWorld world(robot, geometry::environmentOf(scene));
  PlacementReport report;
  report.stable_poses = stablePoses(object);
  std::cout << report.stable_poses.size() << " stable poses (face normal in the object frame, pointing down):\n";
  for (const auto& s : report.stable_poses) {
    std::cout << "  #" << s.id << " [" << std::setprecision(2) << s.face_normal.transpose() << "] margin "
              << std::setprecision(1) << s.margin * 1000 << " mm, tips at " << s.tip_angle * 180 / M_PI << " deg"
              << (s.less_stable ? " (less stable)" : "") << "\n";
  }
  const PlacementPlanner planner(object, report.stable_poses, scene, world);
  const auto start = std::chrono::steady_clock::now();
  if (p.target.empty()) {
    report.placements = planner.everywhere();
    std::map<std::string, int> per_surface;
    for (const auto& pl : report.placements) ++per_surface[pl.surface];
    std::cout << report.placements.size() << " placements in " << std::setprecision(1) << msSince(start) << " ms:\n";
    for (const auto& s : scene.support_surfaces) std::cout << "  " << s.id << ": " << per_surface[s.id] << "\n";
  } else {
    const PlacementTarget target = parsePlacementTarget(p.target);
    report.placements = planner.forTarget(target);
    std::cout << report.placements.size() << " candidate placements for the target (" << std::setprecision(1)
              << msSince(start) << " ms)\n";
    if (report.placements.empty()) {
      std::cout << "no placement: " << planner.whyNot(target) << "\n";
      return 1;
    }
    const GraspSet grasps = planGrasps(object, handModel(*robot, robot->arms().front()));
    GraspReachRequest request;
    report.reachable = reachableGrasps(world, object, grasps.grasps, report.placements, request);
    std::map<std::string, int> per_arm;
    for (const auto& r : report.reachable) ++per_arm[r.arm];
    std::cout << "reachable (grasp, placement, arm), collision-free with the object in the hand, of "
              << grasps.grasps.size() << " grasps x 2 finger orders:\n";
    for (const auto& a : robot->arms()) std::cout << "  " << a.name << ": " << per_arm[a.name] << "\n";
  }
  if (!o.out.empty()) {
    writePlacements(o.out, object, report);
    std::cout << "written to " << o.out << "\n";
  }
  return report.placements.empty() ? 1 : 0;
}

}  // namespace

void addObjectCommands(CLI::App& app, int& exit_code) {
  auto object = std::make_shared<ObjectInput>();
  CLI::App* grasps_cmd = app.add_subcommand("grasps", "Grasps of an object by the robot's parallel hand");
  addObjectOptions(*grasps_cmd, *object);
  grasps_cmd->add_flag("--both", object->both,
                       "Also the pairs of grasps both hands carry it with (exit 1 when there is none)");
  grasps_cmd->callback([object, &exit_code] { exit_code = grasps(*object); });

  auto placement = std::make_shared<PlacementInput>();
  CLI::App* placements_cmd =
      app.add_subcommand("placements", "Stable poses of an object and its placements on a scene's support surfaces");
  addObjectOptions(*placements_cmd, *object);
  placements_cmd->add_option("--scene", placement->scene, "scene.json")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  placements_cmd->add_option("--target", placement->target,
                             "surface=ID,x=X,y=Y[,yaw=DEG][,down=+x|-x|+y|-y|+z|-z]: the candidates there, and which "
                             "grasps each arm reaches them with");
  placements_cmd->callback([object, placement, &exit_code] { exit_code = placements(*object, *placement); });
}

}  // namespace cellplan::app
