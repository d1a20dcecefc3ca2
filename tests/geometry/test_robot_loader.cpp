// Reading robots from files: what a malformed input says, and meshes in each format.

#include <gtest/gtest.h>

#include <fstream>

#include "geometry/errors.h"
#include "geometry/mesh_io.h"
#include "geometry/robot_loader.h"
#include "test_support.h"

namespace cellplan::geometry {
namespace {

// A fresh folder per test, removed afterwards.
class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("cellplan_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  // The error readUrdf gives for a file; fails the test when it gives none.
  std::string urdfError(const std::string& urdf) const {
    const auto path = write("robot.urdf", urdf);
    try {
      readUrdf(path);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no error for:\n" << urdf;
    return "";
  }

  std::filesystem::path dir_;
};

std::string twoLinks(const std::string& joint) {
  return R"(<?xml version="1.0"?><robot name="r"><link name="base"/><link name="arm"/>)" + joint + "</robot>";
}

TEST_F(TempDir, MalformedXmlNamesTheFileAndLine) {
  const std::string error =
      urdfError("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"base\">\n</robot>\n");
  EXPECT_NE(error.find("robot.urdf:"), std::string::npos) << error;
  EXPECT_NE(error.find("malformed XML"), std::string::npos) << error;
}

TEST_F(TempDir, RevoluteJointWithoutLimitsIsRefusedByName) {
  const std::string error = urdfError(twoLinks(
      R"(<joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>)"));
  EXPECT_NE(error.find("shoulder"), std::string::npos) << error;
  EXPECT_NE(error.find("limit"), std::string::npos) << error;
}

TEST_F(TempDir, ContinuousJointWithoutLimitIsRefused) {
  // urdfdom accepts it; a planner cannot time a joint with no velocity limit.
  const std::string error = urdfError(twoLinks(
      R"(<joint name="wheel" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>)"));
  EXPECT_NE(error.find("joint 'wheel': no <limit> element"), std::string::npos) << error;
}

TEST_F(TempDir, JointWithZeroVelocityLimitIsRefused) {
  const auto path = write("robot.urdf", twoLinks(R"(<joint name="slide" type="prismatic"><parent link="base"/>
    <child link="arm"/><axis xyz="1 0 0"/><limit lower="0" upper="1" velocity="0" effort="1"/></joint>)"));
  try {
    RobotModel model(readUrdf(path));
    FAIL() << "accepted a joint without velocity limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'slide': no velocity limit"), std::string::npos) << e.what();
  }
}

TEST_F(TempDir, UnknownJointTypeIsRefusedByName) {
  const std::string error =
      urdfError(twoLinks(R"(<joint name="twist" type="screw"><parent link="base"/><child link="arm"/></joint>)"));
  EXPECT_NE(error.find("twist"), std::string::npos) << error;
  EXPECT_NE(error.find("screw"), std::string::npos) << error;
}

TEST_F(TempDir, FloatingJointIsRefusedAsUnsupported) {
  const std::string error =
      urdfError(twoLinks(R"(<joint name="free" type="floating"><parent link="base"/><child link="arm"/></joint>)"));
  EXPECT_NE(error.find("joint 'free': type 'floating' is not supported"), std::string::npos) << error;
}

TEST_F(TempDir, MissingMeshNamesTheLinkAndTheMesh) {
  const std::string error = urdfError(R"(<?xml version="1.0"?><robot name="r"><link name="base">
    <collision><geometry><mesh filename="meshes/base.stl"/></geometry></collision></link></robot>)");
  EXPECT_NE(error.find("link 'base'"), std::string::npos) << error;
  EXPECT_NE(error.find("meshes/base.stl"), std::string::npos) << error;
  EXPECT_NE(error.find("not found"), std::string::npos) << error;
}

TEST_F(TempDir, MissingFileIsAnInputError) {
  EXPECT_THROW(readUrdf(dir_ / "absent.urdf"), InputError);
  EXPECT_THROW(readRobotDescription(dir_ / "absent.robot.json"), InputError);
}

// A unit cube with corners at 0 and 1, as ASCII STL, OBJ and PLY.
const char* kCubeObj = R"(v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
)";

std::string cubePly() {
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  ply += "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
  for (const char* f :
       {"0 2 1", "0 3 2", "4 5 6", "4 6 7", "0 1 5", "0 5 4", "1 2 6", "1 6 5", "2 3 7", "2 7 6", "3 0 4", "3 4 7"}) {
    ply += std::string("3 ") + f + "\n";
  }
  return ply;
}

std::string cubeStl() {
  const double v[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::string stl = "solid cube\n";
  for (const auto& t : f) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (int i : t)
      stl += "vertex " + std::to_string(v[i][0]) + " " + std::to_string(v[i][1]) + " " + std::to_string(v[i][2]) + "\n";
    stl += "endloop\nendfacet\n";
  }
  return stl + "endsolid cube\n";
}

// The same cube as COLLADA (one triangle list), the format of most published robot meshes.
std::string cubeDae() {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="cube" name="cube"><mesh>
    <source id="cube-positions"><float_array id="cube-array" count="24">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</float_array>
      <technique_common><accessor source="#cube-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="cube-vertices"><input semantic="POSITION" source="#cube-positions"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#cube-vertices" offset="0"/>
      <p>0 2 1 0 3 2 4 5 6 4 6 7 0 1 5 0 5 4 1 2 6 1 6 5 2 3 7 2 7 6 3 0 4 3 4 7</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="cube-node">
    <instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}

TEST_F(TempDir, MeshesLoadFromStlObjPlyAndDaeWithScale) {
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"cube.obj", kCubeObj}, {"cube.ply", cubePly()}, {"cube.stl", cubeStl()}, {"cube.dae", cubeDae()}}) {
    const TriangleMesh mesh = loadMesh(write(name, text), Eigen::Vector3d(0.001, 0.002, 0.003));
    EXPECT_EQ(mesh.triangles.size(), 12u) << name;
    Eigen::Vector3d lo = mesh.vertices.front(), hi = mesh.vertices.front();
    for (const auto& p : mesh.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    EXPECT_TRUE((hi - lo).isApprox(Eigen::Vector3d(0.001, 0.002, 0.003), 1e-9))
        << name << ": " << (hi - lo).transpose();
  }
}

TEST_F(TempDir, UrdfCollisionMeshIsReadRelativeToTheUrdf) {
  std::filesystem::create_directories(dir_ / "meshes");
  write("meshes/cube.obj", kCubeObj);
  const auto d = readUrdf(write("robot.urdf", R"(<?xml version="1.0"?><robot name="r"><link name="base">
    <collision><geometry><mesh filename="meshes/cube.obj" scale="0.1 0.1 0.1"/></geometry></collision></link></robot>)"));
  ASSERT_EQ(d.links.size(), 1u);
  ASSERT_EQ(d.links[0].collision.size(), 1u);
  const auto& mesh = std::get<Mesh>(d.links[0].collision[0].geometry);
  EXPECT_EQ(mesh.mesh->triangles.size(), 12u);
}

TEST_F(TempDir, CorruptMeshIsAnInputErrorNamingIt) {
  const auto path = write("broken.stl", "solid x\nfacet normal 0 0\n");
  try {
    loadMesh(path);
    FAIL() << "accepted a corrupt mesh";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.stl"), std::string::npos) << e.what();
  }
}

TEST_F(TempDir, StaleSelfCollisionMatrixIsRefused) {
  // A copy of the HiroNX description whose URDF differs from the one the matrix was made for.
  const auto source = test::hironxDescription().parent_path();
  for (const char* f : {"hironx.robot.json", "hironx.self_collision.json", "hironx.urdf"}) {
    std::filesystem::copy_file(source / f, dir_ / f);
  }
  std::ofstream(dir_ / "hironx.urdf", std::ios::app) << "<!-- edited -->\n";
  try {
    readRobotDescription(dir_ / "hironx.robot.json");
    FAIL() << "accepted a stale self-collision matrix";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another version of the URDF"), std::string::npos) << e.what();
  }
}

TEST_F(TempDir, DescriptionWithUnknownGroupJointIsRefused) {
  const auto source = test::hironxDescription().parent_path();
  std::filesystem::copy_file(source / "hironx.urdf", dir_ / "hironx.urdf");
  const auto file = write("bad.robot.json", R"({"format": "cellplan.robot", "version": 1, "urdf": "hironx.urdf",
    "groups": [{"name": "rarm", "joints": ["RARM_JOINT0", "RARM_JOINT9"]}]})");
  try {
    RobotModel model(readRobotDescription(file));
    FAIL() << "accepted an unknown joint";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("group 'rarm': unknown joint 'RARM_JOINT9'"), std::string::npos) << e.what();
  }
}

TEST(RobotLoader, HironxDescriptionHasItsGroupsArmsAndNamedPoses) {
  const RobotModel& robot = *test::hironx();
  EXPECT_EQ(robot.variableCount(), 17);  // chest, 2 head, 2 x 6 arm, 2 hands
  for (const char* g : {"torso", "head", "rarm", "larm", "rhand", "lhand"}) EXPECT_NE(robot.findGroup(g), nullptr) << g;
  // The configuration's first 15 entries are in the real controller's order (the .pos format).
  const std::vector<std::string> controller_order{"CHEST_JOINT0", "HEAD_JOINT0", "HEAD_JOINT1", "RARM_JOINT0",
                                                  "RARM_JOINT1",  "RARM_JOINT2", "RARM_JOINT3", "RARM_JOINT4",
                                                  "RARM_JOINT5",  "LARM_JOINT0", "LARM_JOINT1", "LARM_JOINT2",
                                                  "LARM_JOINT3",  "LARM_JOINT4", "LARM_JOINT5"};
  for (int v = 0; v < 15; ++v) EXPECT_EQ(robot.variableName(v), controller_order[static_cast<std::size_t>(v)]);
  EXPECT_EQ(robot.armNamed("right").base_variables, std::vector<int>{0});  // the chest
  for (const char* p : {"initial", "factory_initial", "off"}) EXPECT_TRUE(robot.withinLimits(robot.namedPose(p))) << p;
  EXPECT_THROW(robot.namedPose("dance"), InputError);
}

// A value a hair past its limit is said with the overshoot, not printed as the limit itself.
TEST(RobotModel, ALimitViolationSaysByHowMuch) {
  const RobotModel& robot = *test::hironx();
  Eigen::VectorXd q = robot.defaultConfiguration();
  const int v = robot.groupNamed("rarm").variables[1];
  q[v] = robot.upperLimits()[v] + 2e-7;
  const std::string why = robot.limitViolation(q).value_or("");
  EXPECT_EQ(why.rfind("RARM_JOINT1 = 1.0472002 outside [-2.44346, 1.0472], 2e-07 rad beyond", 0), 0u) << why;
}

}  // namespace
}  // namespace cellplan::geometry
