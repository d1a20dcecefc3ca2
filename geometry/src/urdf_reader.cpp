// URDF -> RobotDescription with urdfdom. urdfdom reports its errors through console_bridge,
// so they are captured with an output handler and put into the exception.

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <mutex>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/mesh_io.h"
#include "geometry/robot_loader.h"

namespace cellplan::geometry {
namespace {

class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors += (errors.empty() ? "" : "; ") + text;
  }
  std::string errors;
};

// urdfdom's parser is not thread-safe with a swapped console handler; one parse at a time.
std::mutex parse_mutex;

urdf::ModelInterfaceSharedPtr parse(const std::filesystem::path& file, const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw InputError(file.string() + ":" + std::to_string(doc.ErrorRow()) + ":" + std::to_string(doc.ErrorCol()) +
                     ": malformed XML: " + doc.ErrorDesc());
  }
  std::lock_guard lock(parse_mutex);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw InputError(file.string() + ": invalid URDF: " + (handler.errors.empty() ? "unknown error" : handler.errors));
  }
  return model;
}

Pose toPose(const urdf::Pose& p) {
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  return T;
}

std::filesystem::path resolveMesh(const std::filesystem::path& urdf_file, const std::string& uri) {
  const std::filesystem::path dir = urdf_file.parent_path();
  if (uri.rfind("file://", 0) == 0) return uri.substr(7);
  if (uri.rfind("package://", 0) == 0) {
    // package://<pkg>/<rest>: the URDF is taken to sit in a folder of the package's tree.
    const std::string rest = uri.substr(10);
    const auto slash = rest.find('/');
    return dir.parent_path() / (slash == std::string::npos ? rest : rest.substr(slash + 1));
  }
  const std::filesystem::path p(uri);
  return p.is_absolute() ? p : dir / p;
}

ShapeGeometry toShape(const std::filesystem::path& file, const std::string& link, const urdf::Geometry& g) {
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      return Box{Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z)};
    }
    case urdf::Geometry::SPHERE:
      return Sphere{static_cast<const urdf::Sphere&>(g).radius};
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      return Cylinder{c.radius, c.length};
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      const auto path = resolveMesh(file, m.filename);
      try {
        auto mesh = std::make_shared<TriangleMesh>(loadMesh(path, Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z)));
        return Mesh{std::move(mesh), false};
      } catch (const InputError& e) {
        throw InputError(file.string() + ": link '" + link + "': collision mesh '" + m.filename + "': " + e.what());
      }
    }
  }
  throw InputError(file.string() + ": link '" + link + "': unsupported collision geometry");
}

JointType toJointType(const std::filesystem::path& file, const urdf::Joint& j) {
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
      return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::kContinuous;
    case urdf::Joint::PRISMATIC:
      return JointType::kPrismatic;
    case urdf::Joint::FIXED:
      return JointType::kFixed;
    case urdf::Joint::FLOATING:
      throw InputError(file.string() + ": joint '" + j.name + "': type 'floating' is not supported");
    case urdf::Joint::PLANAR:
      throw InputError(file.string() + ": joint '" + j.name + "': type 'planar' is not supported");
    default:
      break;
  }
  throw InputError(file.string() + ": joint '" + j.name + "': unknown joint type");
}

}  // namespace

RobotDescription readUrdf(const std::filesystem::path& urdf_file) {
  const std::string xml = readTextFile(urdf_file);
  const urdf::ModelInterfaceSharedPtr model = parse(urdf_file, xml);
  RobotDescription d;
  d.name = model->getName();
  d.source = urdf_file;
  d.urdf_fingerprint = fileFingerprint(urdf_file);
  for (const auto& [name, link] : model->links_) {
    RobotDescription::Link l{name, {}};
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry) continue;
      l.collision.push_back(PlacedShape{toShape(urdf_file, name, *c->geometry), toPose(c->origin)});
    }
    d.links.push_back(std::move(l));
  }
  for (const auto& [name, joint] : model->joints_) {
    RobotDescription::Joint j;
    j.name = name;
    j.type = toJointType(urdf_file, *joint);
    j.parent = joint->parent_link_name;
    j.child = joint->child_link_name;
    j.T_parent_joint = toPose(joint->parent_to_joint_origin_transform);
    j.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
    if (j.type != JointType::kFixed) {
      if (!joint->limits) throw InputError(urdf_file.string() + ": joint '" + name + "': no <limit> element");
      j.limits =
          JointLimits{joint->limits->lower, joint->limits->upper, joint->limits->velocity, joint->limits->effort};
    }
    if (joint->mimic)
      j.mimic = RobotDescription::Mimic{joint->mimic->joint_name, joint->mimic->multiplier, joint->mimic->offset};
    d.joints.push_back(std::move(j));
  }
  return d;
}

std::string fileFingerprint(const std::filesystem::path& file) {
  // FNV-1a, 64 bit: enough to notice an edited file, not a security measure.
  const std::string text = readTextFile(file);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  std::ostringstream out;
  out << std::hex << h;
  return out.str();
}

}  // namespace cellplan::geometry
