// The checks every reader of a user's file goes through (issue 13): JSON depth, numbers, output
// folders and files, meshes (non-finite vertices, degenerate triangles) and scene.json fields.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "geometry/mesh_io.h"
#include "geometry/scene.h"
#include "test_meshes.h"

namespace cellplan::geometry {
namespace {

namespace fs = std::filesystem;

// The message of the InputError `f` throws; "" when it throws none.
template <typename F>
std::string inputError(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

class InputFiles : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("cellplan_input_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                  "_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path write(const std::string& name, const std::string& text) {
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name, std::ios::binary) << text;
    return dir / name;
  }
  // A unit box as OBJ text (boxMesh's corners, first the one at -0.5), the first vertex's line
  // replaced by `first_vertex`, `extra` lines appended (more vertices and faces).
  fs::path cube(const std::string& name, const std::string& first_vertex = "v -0.5 -0.5 -0.5",
                const std::string& extra = "") {
    const TriangleMesh box = test::boxMesh(Eigen::Vector3d::Ones());
    std::ostringstream obj;
    obj << first_vertex << "\n";
    for (std::size_t i = 1; i < box.vertices.size(); ++i) obj << "v " << box.vertices[i].transpose() << "\n";
    for (const auto& t : box.triangles) obj << "f " << (t.array() + 1).transpose() << "\n";
    return write(name, obj.str() + extra);
  }
  // scene.json with one table (its fields as given) and the obstacles' JSON.
  fs::path scene(const std::string& table_fields, const std::string& obstacles = "[]",
                 const std::string& up = "[0, 0, 1]") {
    return write("scene.json", R"({"format": "cellplan.scene", "version": 1, "up": )" + up +
                                   R"(, "support_surfaces": [{)" + table_fields + R"(}], "obstacles": )" + obstacles +
                                   "}");
  }
  const std::string table =
      R"("id": "table", "normal": [0, 0, 1], "offset": 0.2, "polygon": [[0, 0, -0.2], [1, 0, -0.2], [1, 1, -0.2], [0, 1, -0.2]])";
};

TEST_F(InputFiles, JsonDepthIsLimitedOutsideStrings) {
  EXPECT_EQ(inputError([] { checkJsonDepth(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']'), "f"); }),
            "");
  EXPECT_NE(
      inputError([] { checkJsonDepth(std::string(100000, '['), "f.json"); }).find("f.json: JSON nested more than 64"),
      std::string::npos);
  // Brackets inside strings, escaped quotes included, are text.
  EXPECT_EQ(inputError([] { checkJsonDepth(R"({"a": "\"[[[[)" + std::string(200, '[') + R"("})", "f"); }), "");
  const fs::path deep = write("deep.json", std::string(100000, '['));
  EXPECT_NE(inputError([&] { readJsonText(deep); }).find("nested more than"), std::string::npos);
  EXPECT_NE(inputError([&] { readJsonText(dir); }).find("not a regular file"), std::string::npos);
}

TEST_F(InputFiles, NumbersMustBeFiniteAndInRange) {
  EXPECT_EQ(finiteIn(0.5, 0, 1, "x"), 0.5);
  EXPECT_EQ(inputError([] { finiteIn(std::nan(""), 0, 1, "--max-velocity"); }),
            "--max-velocity: nan is not a finite number in [0, 1]");
  EXPECT_NE(inputError([] { finiteIn(-1, 0, 1, "mass"); }), "");
  EXPECT_NE(inputError([] { finiteIn(HUGE_VAL, 0, HUGE_VAL, "x"); }), "");
  EXPECT_EQ(printable("a\xff\n"), "a\\xff\\x0a");
}

TEST_F(InputFiles, OutputFolderRefusedWhenItHoldsSomething) {
  const fs::path out = dir / "out";
  EXPECT_EQ(checkOutputFolder(out, false, "-o"), out);  // absent: fine
  fs::create_directories(out);
  EXPECT_EQ(checkOutputFolder(out.string() + "/", false, "-o"), out);  // empty, trailing '/' is the folder
  write("out/notes.txt", "keep me");
  EXPECT_NE(inputError([&] { checkOutputFolder(out, false, "-o"); }).find("not empty (give --force"),
            std::string::npos);
  EXPECT_EQ(checkOutputFolder(out, true, "-o"), out);
  EXPECT_NE(inputError([&] { checkOutputFolder(out / "notes.txt", true, "-o"); }).find("is a file"), std::string::npos);
  EXPECT_NE(inputError([] { checkOutputFolder(".", true, "-o"); }).find("current folder"), std::string::npos);
  EXPECT_NE(inputError([] { checkOutputFolder("/", true, "-o"); }).find("current folder"), std::string::npos);
}

TEST_F(InputFiles, ReplaceFolderSwapsWholeAndLeavesNoSibling) {
  write("old/a.txt", "old");
  write("new/b.txt", "new");
  replaceFolder(dir / "new", dir / "old/");
  EXPECT_TRUE(fs::exists(dir / "old/b.txt"));
  EXPECT_FALSE(fs::exists(dir / "old/a.txt"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);
  EXPECT_EQ(temporarySibling(dir / "old").parent_path(), dir);
}

TEST_F(InputFiles, FileOutputNamingAFolderIsRefusedAndLeavesNoTmp) {
  fs::create_directories(dir / "plan.json");
  EXPECT_NE(inputError([&] { checkOutputFile(dir / "plan.json", "-o"); }).find("is a folder"), std::string::npos);
  EXPECT_NE(inputError([&] { checkOutputFile(dir.string() + "/x/", "-o"); }).find("is a folder"), std::string::npos);
  EXPECT_NE(inputError([&] { checkOutputFile(dir / "no/plan.json", "-o"); }).find("does not exist"), std::string::npos);
  EXPECT_NE(inputError([&] { writeFileAtomically(dir / "plan.json", "{}"); }).find("is a folder"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "plan.json.tmp"));
}

TEST_F(InputFiles, MeshWithANanVertexIsRefused) {
  EXPECT_EQ(readMeshFile(cube("ok.obj")).mesh.triangles.size(), 12u);
  EXPECT_NE(inputError([&] { readMeshFile(cube("nan.obj", "v nan 0 0")); }).find("nan.obj: vertex 0 is (nan"),
            std::string::npos);
  EXPECT_NE(inputError([&] { readMeshFile(cube("far.obj", "v 1e300 0 0")); }).find("far.obj: vertex 0"),
            std::string::npos);
}

TEST_F(InputFiles, DegenerateTrianglesAreDroppedAndCounted) {
  // A sliver (three collinear corners) and a triangle with a repeated corner.
  const MeshFile read = readMeshFile(cube("slivers.obj", "v -0.5 -0.5 -0.5", "v 1.5 -0.5 -0.5\nf 1 2 9\nf 1 1 2\n"));
  EXPECT_EQ(read.degenerate_triangles, 2);
  EXPECT_EQ(read.mesh.triangles.size(), 12u);
  const fs::path flat = write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  EXPECT_NE(inputError([&] { readMeshFile(flat); }).find("no triangles with an area"), std::string::npos);
}

TEST_F(InputFiles, TruncatedOrBrokenPlyIsRefusedBeforeAssimp) {
  const fs::path good = dir / "cube.ply";
  saveMesh(good, readMeshFile(cube("c.obj")).mesh);
  EXPECT_EQ(readMeshFile(good).mesh.triangles.size(), 12u);
  const std::string text = readTextFile(good);
  const fs::path cut = write("cut.ply", text.substr(0, text.find("end_header") + 12));  // assimp read past the end
  EXPECT_NE(inputError([&] { readMeshFile(cut); }).find("the body ends"), std::string::npos);
  std::string no_end = text;
  no_end.replace(no_end.find("end_header"), 10,
                 "end_h\xd6"
                 "ader");  // assimp looped for ever
  EXPECT_NE(inputError([&] { readMeshFile(write("noend.ply", no_end)); }).find("PLY"), std::string::npos);
  std::string blank = text;
  blank.insert(blank.find("property float y"), "\n\n");  // assimp crashed on it
  EXPECT_NE(inputError([&] { readMeshFile(write("blank.ply", blank)); }).find("PLY: header line"), std::string::npos);
  std::string numbered = text;
  numbered.replace(numbered.find("element face"), 12, "element 2147483647");  // assimp asked for 48 GB
  EXPECT_NE(inputError([&] { readMeshFile(write("numbered.ply", numbered)); }).find("PLY: header line"),
            std::string::npos);
  EXPECT_NE(inputError([&] { readMeshFile(write("m.3ds", "x")); }).find("not a mesh file this reads"),
            std::string::npos);
}

TEST_F(InputFiles, SceneFieldsAreValidated) {
  cube("wall.obj");
  const std::string wall = R"([{"id": "wall", "mesh": "wall.obj", "kind": "wall_slab"}])";
  EXPECT_EQ(inputError([&] { readScene(scene(table, wall)); }), "");
  const auto error = [&](const std::string& fields, const std::string& obstacles = "[]",
                         const std::string& up = "[0, 0, 1]") {
    return inputError([&] { readScene(scene(fields, obstacles, up)); });
  };
  EXPECT_NE(error(table, "[]", "[0, 0, 0]").find("up [0 0 0] is not a unit vector"), std::string::npos);
  EXPECT_NE(error(table, "[]", "[0, 0, 1e400]").find("number overflow"), std::string::npos);  // JSON has no infinity
  EXPECT_NE(
      error(R"("id": "t", "normal": [0, 0, 0], "offset": 0, "polygon": [[0,0,0],[1,0,0],[1,1,0]])").find("normal"),
      std::string::npos);
  EXPECT_NE(
      error(R"("id": "t", "normal": [0, 0, 1], "offset": 1e300, "polygon": [[0,0,0],[1,0,0],[1,1,0]])").find("offset"),
      std::string::npos);
  EXPECT_NE(error(R"("id": "t", "normal": [0, 0, 1], "offset": 0, "polygon": [[0,0,0],[1,0,0],[1,0,0],[0,0,0]])")
                .find("3 distinct"),
            std::string::npos);
  // A bow tie: its edges cross.
  EXPECT_NE(error(R"("id": "t", "normal": [0, 0, 1], "offset": 0, "polygon": [[0,0,0],[1,1,0],[1,0,0],[0,1,0]])")
                .find("cross"),
            std::string::npos);
  EXPECT_NE(error(R"("id": "t", "normal": [0, 0, 1], "offset": 0, "polygon": [[0,0,0],[0,1,0],[1,1,0],[1,0,0]])")
                .find("clockwise"),
            std::string::npos);
  EXPECT_NE(error(table, R"([{"id": "a", "mesh": "wall.obj"}, {"id": "a", "mesh": "wall.obj"}])")
                .find("obstacle 'a': the id"),
            std::string::npos);
  EXPECT_NE(error(table, R"([{"id": "a", "mesh": "../wall.obj"}])").find("outside the scene's folder"),
            std::string::npos);
  EXPECT_NE(error(table, R"([{"id": "a", "mesh": "wall.obj", "kind": "cnovex"}])").find("kind 'cnovex'"),
            std::string::npos);
  cube("huge.obj", "v 0 0 1000");
  EXPECT_NE(error(table, R"([{"id": "big", "mesh": "huge.obj"}])")
                .find("obstacle 'big': " + (dir / "huge.obj").string() + ": a vertex is more than 100 m"),
            std::string::npos);
  cube("nan.obj", "v nan 0 0");
  const std::string nan = error(table, R"([{"id": "cage", "mesh": "nan.obj"}])");
  EXPECT_NE(nan.find("scene.json: obstacle 'cage': " + (dir / "nan.obj").string() + ": vertex 0"), std::string::npos)
      << nan;
}

// Perceived objects round-trip through scene.json, and a bad one is refused naming it.
TEST_F(InputFiles, PerceivedObjectsAreWrittenReadBackAndValidated) {
  cube("box.obj");
  const auto withObjects = [&](const std::string& objects) {
    return write("scene.json", R"({"format": "cellplan.scene", "version": 1, "support_surfaces": [{)" + table +
                                   R"(}], "obstacles": [], "objects": )" + objects + "}");
  };
  const std::string good =
      R"({"id": "object_0", "points": 120, "centroid": [0.5, 0.5, -0.1], "box": {"xyz": [0.5, 0.5, -0.1],
          "rpy": [0, 0, 0.3], "size": [0.05, 0.04, 0.2]}, "support": "table", "mesh": "box.obj"})";
  const Scene read = readScene(withObjects("[" + good + "]"));
  ASSERT_EQ(read.objects.size(), 1u);
  EXPECT_EQ(read.object("object_0").support, "table");
  EXPECT_NEAR(read.objects[0].size.z(), 0.2, 1e-12);
  EXPECT_FALSE(read.objects[0].mesh->vertices.empty());
  // Written and read again: the same object.
  Scene copy = read;
  copy.objects[0].mesh_file = "box.obj";
  const Scene again = readScene(write("scene.json", sceneJson(copy)));
  ASSERT_EQ(again.objects.size(), 1u);
  EXPECT_TRUE(again.objects[0].pose.isApprox(read.objects[0].pose, 1e-9));
  EXPECT_EQ(again.objects[0].points, 120u);
  EXPECT_NE(inputError([&] { (void)again.object("object_9"); }).find("there are: object_0"), std::string::npos);

  const auto error = [&](const std::string& from, const std::string& to) {
    std::string bad = good;
    bad.replace(bad.find(from), from.size(), to);
    return inputError([&] { readScene(withObjects("[" + bad + "]")); });
  };
  EXPECT_NE(error(R"("support": "table")", R"("support": "tray")").find("object 'object_0': support 'tray' is no"),
            std::string::npos);
  EXPECT_NE(error(R"("size": [0.05, 0.04, 0.2])", R"("size": [0.05, 0, 0.2])").find("box size"), std::string::npos);
  EXPECT_NE(error(R"("mesh": "box.obj")", R"("mesh": "../box.obj")").find("outside the scene's folder"),
            std::string::npos);
  EXPECT_NE(error(R"("points": 120)", R"("points": -1)").find("object 'object_0'"), std::string::npos);
  EXPECT_NE(inputError([&] { readScene(withObjects("[" + good + ", " + good + "]")); }).find("not unique"),
            std::string::npos);
}

}  // namespace
}  // namespace cellplan::geometry
