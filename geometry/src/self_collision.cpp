#include "geometry/self_collision.h"

#include <map>
#include <nlohmann/json.hpp>

#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"

namespace cellplan::geometry {
namespace {

using nlohmann::json;

SelfCollisionReason parseReason(const std::filesystem::path& file, const std::string& text) {
  for (auto r : {SelfCollisionReason::kAdjacent, SelfCollisionReason::kAlways, SelfCollisionReason::kNever}) {
    if (toString(r) == text) return r;
  }
  throw InputError(file.string() + ": unknown reason '" + text + "' (adjacent, always, never)");
}

}  // namespace

SelfCollisionMatrix computeSelfCollisionMatrix(const RobotModel& model, const SelfCollisionSampling& sampling) {
  RobotDescription description = model.description();
  description.allowed_collisions.clear();
  auto unrestricted = std::make_shared<const RobotModel>(description);
  const CollisionWorld world(unrestricted, {});
  CollisionData data(world);

  SelfCollisionMatrix matrix{model.description().urdf_fingerprint, sampling.samples, sampling.seed, {}};
  std::map<std::pair<std::string, std::string>, SelfCollisionReason> allowed;
  auto key = [](std::string a, std::string b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); };
  for (const auto& j : model.joints()) {
    allowed[key(model.link(j.parent).name, model.link(j.child).name)] = SelfCollisionReason::kAdjacent;
  }

  std::map<std::pair<std::string, std::string>, int> hits;
  std::mt19937_64 rng(sampling.seed);
  CollisionRequest all;
  all.environment = false;
  all.all_pairs = true;
  for (int s = 0; s < sampling.samples; ++s) {
    for (const auto& p : checkCollision(world, data, unrestricted->randomConfiguration(rng), {}, all).pairs) {
      ++hits[key(p.body_a, p.body_b)];
    }
    if (sampling.progress && (s + 1) % 1000 == 0) sampling.progress(s + 1, sampling.samples);
  }
  for (std::size_t a = 0; a < model.links().size(); ++a) {
    for (std::size_t b = a + 1; b < model.links().size(); ++b) {
      const Link& la = model.links()[a];
      const Link& lb = model.links()[b];
      if (la.collision.empty() || lb.collision.empty()) continue;
      const auto k = key(la.name, lb.name);
      if (allowed.count(k)) continue;
      const int n = hits.count(k) ? hits[k] : 0;
      if (n == 0) allowed[k] = SelfCollisionReason::kNever;
      if (n == sampling.samples) allowed[k] = SelfCollisionReason::kAlways;
    }
  }
  for (const auto& [k, reason] : allowed) {
    const auto la = model.findLink(k.first), lb = model.findLink(k.second);
    if (model.link(*la).collision.empty() || model.link(*lb).collision.empty()) continue;
    matrix.allowed.push_back({k.first, k.second, reason});
  }
  return matrix;
}

SelfCollisionMatrix readSelfCollisionMatrix(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    throw InputError(file.string() +
                     ": self-collision matrix not found; create it with `cellplan robot self-collision --write`");
  }
  const std::string text = readJsonText(file);
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "cellplan.self_collision" || j.value("version", 0) != 1) {
      throw InputError(file.string() + ": expected \"format\": \"cellplan.self_collision\", \"version\": 1");
    }
    SelfCollisionMatrix m{
        j.at("urdf_fingerprint").get<std::string>(), j.at("samples").get<int>(), j.at("seed").get<std::uint64_t>(), {}};
    for (const auto& p : j.at("allowed")) {
      m.allowed.push_back({p.at("a").get<std::string>(), p.at("b").get<std::string>(),
                           parseReason(file, p.at("reason").get<std::string>())});
    }
    return m;
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + printable(e.what()));
  }
}

void writeSelfCollisionMatrix(const std::filesystem::path& file, const SelfCollisionMatrix& matrix) {
  json j{{"format", "cellplan.self_collision"}, {"version", 1},        {"urdf_fingerprint", matrix.urdf_fingerprint},
         {"samples", matrix.samples},           {"seed", matrix.seed}, {"allowed", json::array()}};
  for (const auto& p : matrix.allowed) {
    j["allowed"].push_back({{"a", p.link_a}, {"b", p.link_b}, {"reason", std::string(toString(p.reason))}});
  }
  writeFileAtomically(file, j.dump(1) + "\n");
}

}  // namespace cellplan::geometry
