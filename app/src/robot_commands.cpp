#include "robot_commands.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>

#include "configuration_input.h"
#include "geometry/arm_ik.h"
#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "geometry/kinematics.h"
#include "geometry/robot_loader.h"
#include "geometry/self_collision.h"
#include "planning/reachability.h"

namespace cellplan::app {
namespace {

using namespace geometry;

struct RobotOptions {
  std::string robot = defaultRobotPath();
  ConfigurationInput configuration;
};

void addRobotOption(CLI::App& cmd, RobotOptions& o) {
  cmd.add_option("--robot", o.robot, "Robot description (.robot.json) or URDF")->capture_default_str();
}

void addConfigurationOptions(CLI::App& cmd, RobotOptions& o) {
  cmd.add_option("--pose", o.configuration.pose, "Named pose to start from (default: initial)");
  cmd.add_option("--q", o.configuration.q, "All joint values, in the robot's variable order")
      ->expected(1, -1)
      ->check(finiteNumberIn(-1e3, 1e3));
  cmd.add_option("--set", o.configuration.set, "NAME=VALUE for a joint, GROUP=v1,v2,... for a group");
  cmd.add_flag("--deg", o.configuration.degrees, "Joint values and angles in degrees");
}

void printGroupValues(const RobotModel& robot, const Eigen::VectorXd& q, double unit) {
  for (const auto& g : robot.groups()) {
    std::cout << "  " << std::setw(6) << std::left << g.name << std::right;
    for (int v : g.variables) std::cout << " " << std::setw(9) << std::fixed << std::setprecision(4) << q[v] / unit;
    std::cout << "\n";
  }
}

int info(const RobotOptions& o) {
  const auto robot = loadRobot(o.robot);
  std::cout << "robot " << robot->name() << " from " << o.robot << "\n"
            << robot->links().size() << " links, " << robot->joints().size() << " joints, " << robot->variableCount()
            << " configuration variables\n\njoints (variable order):\n";
  for (int v = 0; v < robot->variableCount(); ++v) {
    const Joint& j = robot->joint(robot->variableJoint(v));
    std::cout << "  " << std::setw(2) << v << " " << std::setw(20) << std::left << j.name << std::setw(11)
              << toString(j.type) << std::right << " [" << std::setw(9) << std::fixed << std::setprecision(5)
              << j.limits.lower << ", " << std::setw(9) << j.limits.upper << "]  v " << j.limits.velocity << "\n";
  }
  std::cout << "\ngroups:\n";
  for (const auto& g : robot->groups()) {
    std::cout << "  " << g.name << ":";
    for (auto j : g.joints) std::cout << " " << robot->joint(j).name;
    std::cout << "\n";
  }
  const auto names = robot->namedPoseNames();
  const Eigen::VectorXd q0 = robot->defaultConfiguration();
  std::cout << "\narms (TCP at the default configuration: the initial pose, else neutral):\n";
  for (const auto& a : robot->arms()) {
    std::cout << "  " << a.name << ": group " << robot->armGroup(a).name << ", TCP " << robot->link(a.tcp).name << " "
              << formatPose(tcpPose(*robot, a, q0)) << "\n";
  }
  std::cout << "\nnamed poses:";
  for (const auto& n : names) std::cout << " " << n;
  int counts[3] = {0, 0, 0};
  for (const auto& p : robot->description().allowed_collisions) ++counts[static_cast<int>(p.reason)];
  const CollisionWorld world(robot, {});
  std::cout << "\n\nself-collision: " << world.checkedSelfPairs() << " link pairs checked; allowed: " << counts[0]
            << " adjacent, " << counts[1] << " always, " << counts[2] << " never in collision\n";
  return 0;
}

int fk(const RobotOptions& o, const std::vector<std::string>& links) {
  const auto robot = loadRobot(o.robot);
  const Eigen::VectorXd q = resolveConfiguration(*robot, o.configuration);
  std::cout << "configuration (" << (o.configuration.degrees ? "deg" : "rad") << "):\n";
  printGroupValues(*robot, q, o.configuration.degrees ? std::numbers::pi / 180 : 1.0);
  for (const auto& a : robot->arms()) {
    std::cout << a.name << " TCP: " << formatPose(tcpPose(*robot, a, q), o.configuration.degrees) << "\n";
  }
  for (const auto& l : links)
    std::cout << l << ": " << formatPose(linkPose(*robot, robot->linkNamed(l), q), o.configuration.degrees) << "\n";
  return 0;
}

struct IkOptions {
  std::string arm = "right";
  std::vector<double> xyz, rpy;
  bool free_chest = false;
};

int ik(const RobotOptions& o, const IkOptions& k) {
  const auto robot = loadRobot(o.robot);
  const double unit = o.configuration.degrees ? std::numbers::pi / 180 : 1.0;
  const Pose target = poseFromXyzRpy(Eigen::Vector3d(k.xyz[0], k.xyz[1], k.xyz[2]),
                                     Eigen::Vector3d(k.rpy[0], k.rpy[1], k.rpy[2]) * unit);
  const ArmIkSolver solver(*robot, k.arm);
  IkRequest request;
  request.seed = resolveConfiguration(*robot, o.configuration);
  request.free_chest = k.free_chest;
  const auto start = std::chrono::steady_clock::now();
  const IkResult result = solver.solve(target, request);
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  std::cout << k.arm << " arm, TCP target " << formatPose(target, o.configuration.degrees) << "\n";
  if (!result.solved()) {
    std::cout << "unreachable (" << toString(result.status) << "): " << result.reason << "\n";
    return 1;
  }
  const CollisionWorld world(robot, {});
  CollisionData data(world);
  const JointGroup& group = robot->armGroup(solver.arm());
  std::cout << result.solutions.size() << " solution(s) within joint limits in " << std::fixed << std::setprecision(1)
            << us << " us (" << group.name << (k.free_chest ? ", then chest" : "") << ", "
            << (o.configuration.degrees ? "deg" : "rad") << "):\n";
  for (std::size_t i = 0; i < result.solutions.size(); ++i) {
    const Eigen::VectorXd& q = result.solutions[i];
    std::cout << "  " << std::setw(2) << i << ":";
    for (int v : group.variables) std::cout << " " << std::setw(9) << std::setprecision(4) << q[v] / unit;
    for (int v : solver.arm().base_variables) {
      if (k.free_chest) std::cout << "   chest " << std::setw(8) << q[v] / unit;
    }
    const CollisionResult c = checkCollision(world, data, q);
    std::cout << (c.collision ? "   self-collision: " + c.pairs.front().body_a + " <-> " + c.pairs.front().body_b : "")
              << "\n";
  }
  return 0;
}

int check(const RobotOptions& o, bool with_table) {
  const auto robot = loadRobot(o.robot);
  const Eigen::VectorXd q = resolveConfiguration(*robot, o.configuration);
  std::vector<EnvironmentObject> environment;
  if (with_table) environment.push_back(planning::tableObject(planning::TableTop{}));
  const CollisionWorld world(robot, environment);
  CollisionData data(world);
  CollisionRequest request;
  request.all_pairs = true;
  const CollisionResult result = checkCollision(world, data, q, {}, request);
  if (result.collision) {
    std::cout << "in collision, " << result.pairs.size() << " pair(s):\n";
    for (const auto& p : result.pairs) std::cout << "  " << p.body_a << " <-> " << p.body_b << "\n";
    return 1;
  }
  const DistanceResult d = distance(world, data, q);
  std::cout << "collision-free; closest pair " << d.body_a << " <-> " << d.body_b << " at " << std::fixed
            << std::setprecision(4) << d.distance << " m\n";
  return 0;
}

int selfCollision(const RobotOptions& o, int samples, bool write) {
  // The stored matrix may be stale or missing: that is why it is being computed.
  const RobotModel robot(readRobotDescription(o.robot, SelfCollisionMatrixUse::kSkip));
  const std::filesystem::path file = write ? selfCollisionMatrixPath(o.robot) : std::filesystem::path();
  SelfCollisionSampling sampling;
  sampling.samples = samples;
  sampling.progress = [](int done, int total) { std::cerr << "\rsampling " << done << "/" << total << std::flush; };
  const SelfCollisionMatrix matrix = computeSelfCollisionMatrix(robot, sampling);
  std::cerr << "\n";
  int counts[3] = {0, 0, 0};
  for (const auto& p : matrix.allowed) ++counts[static_cast<int>(p.reason)];
  std::cout << matrix.allowed.size() << " allowed pairs from " << samples << " samples: " << counts[0] << " adjacent, "
            << counts[1] << " always, " << counts[2] << " never in collision\n";
  if (write) {
    writeSelfCollisionMatrix(file, matrix);
    std::cout << "written to " << file.string() << "\n";
  }
  return 0;
}

struct ReachOptions {
  planning::TableTop table;
  planning::ReachabilityRequest request;
  std::string json;
};

void printMap(const planning::ReachabilityMap& map) {
  // Seen from above, robot at the bottom facing up: rows far (large x) to near, columns left (+y) to right.
  std::cout << "\n   x \\ y ";
  for (std::size_t iy = map.ys.size(); iy-- > 0;) std::cout << (iy % 4 == 0 ? '|' : ' ');
  std::cout << "\n";
  for (std::size_t ix = map.xs.size(); ix-- > 0;) {
    std::cout << std::fixed << std::setprecision(3) << std::setw(8) << map.xs[ix] << " ";
    for (std::size_t iy = map.ys.size(); iy-- > 0;) {
      const bool right = map.at(0, ix, iy), left = map.arms.size() > 1 && map.at(1, ix, iy);
      std::cout << (right && left ? 'B' : right ? 'R' : left ? 'L' : '.');
    }
    std::cout << "\n";
  }
  std::cout << "         ";
  for (std::size_t iy = map.ys.size(); iy-- > 0;) std::cout << (iy % 4 == 0 ? '|' : ' ');
  std::cout << "\n         seen from above, robot below facing up: columns run from y = " << map.ys.back()
            << " (robot's left) to " << map.ys.front() << " (right), | every 4th\n";
}

int reach(const RobotOptions& o, const ReachOptions& r) {
  const auto robot = loadRobot(o.robot);
  const Eigen::VectorXd seed = resolveConfiguration(*robot, o.configuration);
  const CollisionWorld world(robot, {planning::tableObject(r.table)});
  std::cout << "reachability of top-down grasps, TCP " << r.request.grasp_height
            << " m above a table top at z = " << r.table.height << " m (WAIST frame), x " << r.table.x_range[0] << ".."
            << r.table.x_range[1] << ", y " << r.table.y_range[0] << ".." << r.table.y_range[1] << ", "
            << r.request.step << " m cells, " << r.request.yaw_samples
            << " yaws, collision-free with the robot and the table\n";
  const auto start = std::chrono::steady_clock::now();
  const planning::ReachabilityMap map = planning::computeReachability(world, r.table, seed, r.request);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  printMap(map);
  std::cout << "\nB both arms, R right only, L left only, . neither\n";
  for (std::size_t a = 0; a < map.arms.size(); ++a) {
    std::cout << std::setprecision(1) << map.arms[a] << " arm reaches " << 100 * map.fraction(a) << "% of cells\n";
  }
  std::cout << "both arms reach " << 100 * map.fractionAll() << "% (where a hand-over over the table can happen)\n"
            << map.ik_calls << " IK calls, " << map.collision_checks << " collision checks in " << std::setprecision(3)
            << seconds << " s\n\ncells reached by TCP height above the table (right / left / both):\n";
  // How the reach grows with the grasp height: what an operator needs to know about object sizes.
  for (double h : {0.05, 0.10, 0.15, 0.20, 0.25}) {
    planning::ReachabilityRequest request = r.request;
    request.grasp_height = h;
    const planning::ReachabilityMap m = planning::computeReachability(world, r.table, seed, request);
    std::cout << "  " << std::setprecision(2) << h << " m: " << std::setprecision(1) << 100 * m.fraction(0) << "% / "
              << 100 * (m.arms.size() > 1 ? m.fraction(1) : 0.0) << "% / " << 100 * m.fractionAll() << "%\n";
  }
  if (!r.json.empty()) {
    nlohmann::json j{{"format", "cellplan.reachability"},
                     {"version", 1},
                     {"xs", map.xs},
                     {"ys", map.ys},
                     {"table_height", r.table.height},
                     {"grasp_height", r.request.grasp_height}};
    for (std::size_t a = 0; a < map.arms.size(); ++a) {
      std::vector<int> cells(map.reachable[a].begin(), map.reachable[a].end());
      j["arms"][map.arms[a]] = cells;
    }
    writeFileAtomically(r.json, j.dump() + "\n");
    std::cout << "map written to " << r.json << "\n";
  }
  return 0;
}

}  // namespace

void addRobotCommands(CLI::App& app, int& exit_code) {
  CLI::App* robot = app.add_subcommand("robot", "Inspect the robot model: joints, kinematics, collisions, reach");
  robot->require_subcommand(1);
  auto options = std::make_shared<RobotOptions>();

  CLI::App* info_cmd = robot->add_subcommand("info", "Joints and limits, groups, arms, named poses");
  addRobotOption(*info_cmd, *options);
  info_cmd->callback([options, &exit_code] { exit_code = info(*options); });

  auto links = std::make_shared<std::vector<std::string>>();
  CLI::App* fk_cmd = robot->add_subcommand("fk", "TCP poses (and given links' poses) for a configuration");
  addRobotOption(*fk_cmd, *options);
  addConfigurationOptions(*fk_cmd, *options);
  fk_cmd->add_option("--link", *links, "Also print this link's pose");
  fk_cmd->callback([options, links, &exit_code] { exit_code = fk(*options, *links); });

  auto ik_options = std::make_shared<IkOptions>();
  CLI::App* ik_cmd = robot->add_subcommand("ik", "All IK solutions within the joint limits for a TCP pose");
  addRobotOption(*ik_cmd, *options);
  addConfigurationOptions(*ik_cmd, *options);
  ik_cmd->add_option("--arm", ik_options->arm, "right or left")->capture_default_str();
  ik_cmd->add_option("--xyz", ik_options->xyz, "TCP position in the WAIST frame, m")
      ->expected(3)
      ->required()
      ->check(finiteNumberIn(-kCellScale, kCellScale));
  ik_cmd->add_option("--rpy", ik_options->rpy, "TCP roll pitch yaw (rad, or deg with --deg)")
      ->expected(3)
      ->required()
      ->check(finiteNumberIn(-720, 720));
  ik_cmd->add_flag("--free-chest", ik_options->free_chest, "Let the chest joint turn too");
  ik_cmd->callback([options, ik_options, &exit_code] { exit_code = ik(*options, *ik_options); });

  auto with_table = std::make_shared<bool>(false);
  CLI::App* check_cmd = robot->add_subcommand("check", "Is a configuration in collision, and with what");
  addRobotOption(*check_cmd, *options);
  addConfigurationOptions(*check_cmd, *options);
  check_cmd->add_flag("--table", *with_table, "Add the default table in front of the robot");
  check_cmd->callback([options, with_table, &exit_code] { exit_code = check(*options, *with_table); });

  auto samples = std::make_shared<int>(20000);
  auto write = std::make_shared<bool>(false);
  CLI::App* sc_cmd = robot->add_subcommand("self-collision", "Compute the self-collision matrix by sampling");
  addRobotOption(*sc_cmd, *options);
  sc_cmd->add_option("--samples", *samples, "Random configurations")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sc_cmd->add_flag("--write", *write, "Store it beside the robot description");
  sc_cmd->callback([options, samples, write, &exit_code] { exit_code = selfCollision(*options, *samples, *write); });

  auto reach_options = std::make_shared<ReachOptions>();
  CLI::App* reach_cmd =
      robot->add_subcommand("reach", "Reachability map of both arms over a table in front of the robot");
  addRobotOption(*reach_cmd, *options);
  addConfigurationOptions(*reach_cmd, *options);
  reach_cmd->add_option("--table-height", reach_options->table.height, "Table top z in the WAIST frame, m")
      ->capture_default_str()
      ->check(finiteNumberIn(-2, 2));
  reach_cmd->add_option("--grasp-height", reach_options->request.grasp_height, "TCP above the table top, m")
      ->capture_default_str()
      ->check(finiteNumberIn(0, 1));
  // Below 5 mm the map has millions of cells, each a set of IK calls.
  reach_cmd->add_option("--step", reach_options->request.step, "Cell size, m")
      ->capture_default_str()
      ->check(finiteNumberIn(0.005, 1));
  reach_cmd->add_option("--json", reach_options->json, "Write the map as JSON")->check(outputFile());
  reach_cmd->callback([options, reach_options, &exit_code] { exit_code = reach(*options, *reach_options); });
}

}  // namespace cellplan::app
