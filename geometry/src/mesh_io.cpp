#include "geometry/mesh_io.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"

namespace cellplan::geometry {
namespace {

void appendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& T_parent, const Eigen::Vector3d& scale,
                TriangleMesh& out) {
  const aiMatrix4x4 T = T_parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = T * mesh.mVertices[v];
      out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by aiProcess_SortByPType
      out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) appendNode(scene, *node.mChildren[c], T, scale, out);
}

// A PLY file checked as the format defines it before assimp parses it: assimp's PLY reader loops
// for ever on some broken headers and reads past the end of a truncated binary body (both found
// by tests/fuzz). The header: "ply", "format ascii|binary_little_endian|binary_big_endian 1.0",
// comment / obj_info lines, "element NAME COUNT", "property TYPE NAME" or "property list TYPE
// TYPE NAME", "end_header". The body is walked item by item: every value there, every vertex
// index below the vertex count.
struct PlyProperty {
  std::string name;
  int size = 0;        // bytes of the value (of an item of a list)
  int count_size = 0;  // bytes of a list's count; 0 for a scalar
  bool is_float = false, is_signed = false;
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

std::optional<PlyProperty> plyType(const std::string& type) {
  static const std::map<std::string, PlyProperty> kTypes{
      {"char", {"", 1, 0, false, true}},    {"int8", {"", 1, 0, false, true}},    {"uchar", {"", 1, 0, false, false}},
      {"uint8", {"", 1, 0, false, false}},  {"short", {"", 2, 0, false, true}},   {"int16", {"", 2, 0, false, true}},
      {"ushort", {"", 2, 0, false, false}}, {"uint16", {"", 2, 0, false, false}}, {"int", {"", 4, 0, false, true}},
      {"int32", {"", 4, 0, false, true}},   {"uint", {"", 4, 0, false, false}},   {"uint32", {"", 4, 0, false, false}},
      {"float", {"", 4, 0, true, true}},    {"float32", {"", 4, 0, true, true}},  {"double", {"", 8, 0, true, true}},
      {"float64", {"", 8, 0, true, true}}};
  const auto it = kTypes.find(type);
  return it == kTypes.end() ? std::nullopt : std::optional<PlyProperty>(it->second);
}

// A name of an element or a property: a word that starts with a letter or '_'. assimp's reader
// takes a name made of digits for the count, and a 500-byte file then asks it for 48 GB (found by
// the fuzz campaign).
bool plyName(const std::string& word) {
  const auto identifier = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  return !word.empty() && (std::isalpha(static_cast<unsigned char>(word[0])) || word[0] == '_') &&
         std::all_of(word.begin(), word.end(), identifier);
}

// Reads the PLY header; `in` is left at the body.
std::vector<PlyElement> readPlyHeader(std::istream& in, const std::string& where, std::string& format) {
  std::vector<PlyElement> elements;
  std::string line;
  std::size_t bytes = 0;
  for (int number = 0;; ++number) {
    if (!std::getline(in, line) || (bytes += line.size() + 1) > 64 * 1024) throw InputError(where + "no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (std::any_of(line.begin(), line.end(), [](char c) { return (c < 0x20 && c != '\t') || c >= 0x7f; }))
      throw InputError(where + "binary bytes in header line " + std::to_string(number + 1));
    std::istringstream s(line);
    std::vector<std::string> w;
    for (std::string word; s >> word;) w.push_back(word);
    const auto bad = [&] {
      return InputError(where + "header line " + std::to_string(number + 1) + " '" + line.substr(0, 60) + "'");
    };
    if (number == 0) {
      if (w.size() != 1 || w[0] != "ply") throw bad();
    } else if (number == 1) {
      if (w.size() != 3 || w[0] != "format" || w[2] != "1.0" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        throw bad();
      format = w[1];
    } else if (w.size() == 1 && w[0] == "end_header") {
      return elements;
    } else if (w.empty()) {
      throw bad();  // assimp's reader goes wrong on a blank header line (a crash, found by fuzzing)
    } else if (w[0] == "comment" || w[0] == "obj_info") {
      continue;
    } else if (w[0] == "element") {
      if (w.size() != 3 || !plyName(w[1]) || w[2].empty() ||
          w[2].find_first_not_of("0123456789") != std::string::npos || w[2].size() > 9)
        throw bad();
      elements.push_back({w[1], std::stoull(w[2]), {}});
    } else if (w[0] == "property" && !elements.empty()) {
      std::optional<PlyProperty> p;
      if (w.size() == 3) {
        p = plyType(w[1]);
      } else if (w.size() == 5 && w[1] == "list") {
        const auto count = plyType(w[2]);
        p = plyType(w[3]);
        if (!count || count->is_float) throw bad();
        if (p) p->count_size = count->size;
      }
      if (!p || !plyName(w.back())) throw bad();
      p->name = w.back();
      elements.back().properties.push_back(*p);
    } else {
      throw bad();
    }
  }
}

// One value of the body as a number (the bytes in the file's order), or from the ascii text.
class PlyBody {
 public:
  PlyBody(std::istream& in, std::string format, std::string where)
      : in_(in), format_(std::move(format)), where_(std::move(where)) {}
  double next(int size, bool is_float, bool is_signed) {
    if (format_ == "ascii") {
      std::string word;
      if (!(in_ >> word)) throw InputError(where_ + "the body ends before the header's last element");
      char* end = nullptr;
      const double v = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end != '\0')
        throw InputError(where_ + "'" + word.substr(0, 40) + "' in the body is not a number");
      return v;
    }
    unsigned char b[8];
    if (!in_.read(reinterpret_cast<char*>(b), size))
      throw InputError(where_ + "the body ends before the header's last element");
    if (format_ == "binary_big_endian") std::reverse(b, b + size);
    std::uint64_t u = 0;
    std::memcpy(&u, b, static_cast<std::size_t>(size));  // little-endian machine
    if (is_float) {
      if (size == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      }
      double d;
      std::memcpy(&d, b, 8);
      return d;
    }
    if (is_signed && size < 8 && (u >> (8 * size - 1)) & 1) u |= ~std::uint64_t{0} << (8 * size);
    return is_signed ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
  }

 private:
  std::istream& in_;
  std::string format_, where_;
};

void checkPlyFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string where = file.string() + ": PLY: ";
  std::string format;
  const std::vector<PlyElement> elements = readPlyHeader(in, where, format);
  const auto size = std::filesystem::file_size(file);
  std::uint64_t vertices = 0;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") vertices = e.count;
    // Each item has a byte (ascii: two) or more: a count beyond the file is a lie, found without reading.
    if (e.count > size)
      throw InputError(where + "element " + e.name + " of " + std::to_string(e.count) + " items in a file of " +
                       std::to_string(size) + " bytes");
  }
  PlyBody body(in, format, where);
  for (const PlyElement& e : elements) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.properties) {
        if (p.count_size == 0) {
          body.next(p.size, p.is_float, p.is_signed);
          continue;
        }
        const double n = body.next(p.count_size, false, false);
        if (!(n >= 0 && n <= 1 << 16))
          throw InputError(where + e.name + " " + std::to_string(i) + ": a list of " + std::to_string(n) + " items");
        const bool indices = p.name == "vertex_indices" || p.name == "vertex_index";
        // A face of fewer than 3 corners trips an assertion in assimp's triangulation (an abort).
        if (indices && n < 3)
          throw InputError(where + e.name + " " + std::to_string(i) + ": a face of " + std::to_string(int(n)) +
                           " corners");
        for (int k = 0; k < static_cast<int>(n); ++k) {
          const double v = body.next(p.size, p.is_float, p.is_signed);
          if (indices && !(v >= 0 && v < static_cast<double>(vertices)))
            throw InputError(where + e.name + " " + std::to_string(i) + ": vertex index " + std::to_string(v) + " of " +
                             std::to_string(vertices) + " vertices");
        }
      }
    }
  }
}

}  // namespace

MeshFile readMeshFile(const std::filesystem::path& file, const Eigen::Vector3d& scale) {
  std::error_code ec;  // a name too long for the file system is no mesh either, not an exception
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file.string() + ": mesh file not found");
  }
  checkInputFile(file, kMaxMeshFileBytes);
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  // The formats the project's meshes come in; assimp reads dozens more, each a parser to trust.
  if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".dae")
    throw InputError(file.string() + ": not a mesh file this reads (.obj, .ply, .stl, .dae)");
  if (ext == ".ply") checkPlyFile(file);
  // One importer per thread: making one registers every format loader, which costs more than
  // reading a small mesh. The scene it returns lives until its next ReadFile.
  thread_local Assimp::Importer importer;
  // DAE files carry their own unit and up axis; assimp applies them to the node transforms.
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(file.string() + ": cannot read mesh: " + importer.GetErrorString());
  }
  MeshFile out;
  TriangleMesh& mesh = out.mesh;
  appendNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, mesh);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxMeshCoordinate) {
      std::ostringstream s;
      s << file.string() << ": vertex " << i << " is (" << v.x() << ", " << v.y() << ", " << v.z()
        << "): " << (v.allFinite() ? "absurdly far out" : "not finite");
      throw InputError(s.str());
    }
  }
  const auto degenerate = [&](const Eigen::Vector3i& t) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    // Area against the longest edge squared: a sliver this thin has no normal to speak of.
    const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || (b - a).cross(c - a).norm() <= 1e-12 * longest;
  };
  out.degenerate_triangles = static_cast<int>(std::erase_if(mesh.triangles, degenerate));
  if (mesh.empty()) {
    throw InputError(file.string() + ": mesh has no triangles" +
                     (out.degenerate_triangles
                          ? " with an area (" + std::to_string(out.degenerate_triangles) + " degenerate)"
                          : std::string()));
  }
  return out;
}

TriangleMesh loadMesh(const std::filesystem::path& file, const Eigen::Vector3d& scale) {
  MeshFile read = readMeshFile(file, scale);
  if (read.degenerate_triangles > 0) {
    std::cerr << "warning: " << file.string() << ": " << read.degenerate_triangles << " degenerate triangles dropped\n";
  }
  return std::move(read.mesh);
}

void saveMesh(const std::filesystem::path& file, const TriangleMesh& mesh) {
  std::string ext = file.extension().string();
  const std::string format = ext == ".obj" ? "obj" : ext == ".ply" ? "plyb" : ext == ".stl" ? "stlb" : "";
  if (format.empty()) throw InputError(file.string() + ": mesh format not known (use .obj, .ply or .stl)");
  // A one-mesh scene; aiScene's destructor frees what is handed to it, so arrays are new[]'d.
  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene.mNumMaterials = 1;
  scene.mMeshes = new aiMesh* [1] { new aiMesh() };
  scene.mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mRootNode->mNumMeshes = 1;
  aiMesh& m = *scene.mMeshes[0];
  m.mMaterialIndex = 0;
  m.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m.mNumVertices = static_cast<unsigned>(mesh.vertices.size());
  m.mVertices = new aiVector3D[m.mNumVertices];
  for (unsigned i = 0; i < m.mNumVertices; ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    m.mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()), static_cast<ai_real>(v.z()));
  }
  m.mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  m.mFaces = new aiFace[m.mNumFaces];
  for (unsigned f = 0; f < m.mNumFaces; ++f) {
    m.mFaces[f].mNumIndices = 3;
    m.mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) m.mFaces[f].mIndices[k] = static_cast<unsigned>(mesh.triangles[f][k]);
  }
  const std::filesystem::path tmp = file.string() + ".tmp";
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, tmp.string()) != AI_SUCCESS) {
    throw InputError(file.string() + ": cannot write mesh (" + std::string(exporter.GetErrorString()) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw InputError(file.string() + ": cannot write mesh (" + ec.message() + ")");
}

}  // namespace cellplan::geometry
