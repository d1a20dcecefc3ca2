#include "geometry/segment_check.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <deque>

#include "collision_impl.h"

namespace cellplan::geometry {
namespace {

// Two bodies that must not meet, and how far a point of one can move relative to the other
// over the whole segment.
struct Pair {
  fcl::CollisionObjectd* a;
  fcl::CollisionObjectd* b;
  double travel;
  const std::string* name_a;
  const std::string* name_b;
};

// A piece [f0, f1] of the segment and the pairs not yet proved free on it, with lower bounds on
// their clearances at its ends.
struct Piece {
  double f0, f1;
  std::vector<std::uint32_t> pairs;
  std::vector<double> clear0, clear1;
};

// A held shape's reach from its link's origin (motion_bound.h's radius).
double reachFromLink(const MovableObject& object, const FclShape& shape) {
  return (object.pose * shape.centre).norm() + shape.radius;
}

bool inContact(fcl::CollisionObjectd& a, fcl::CollisionObjectd& b) {
  static const fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  return result.isCollision();
}

fcl::AABBd grown(const fcl::AABBd& box, double by) {
  return fcl::AABBd(box.min_ - Eigen::Vector3d::Constant(by), box.max_ + Eigen::Vector3d::Constant(by));
}

class SegmentProof {
 public:
  SegmentProof(const CollisionWorld& world, CollisionData& data, const std::vector<MovableObject>& objects,
               const SegmentCheckOptions& options)
      : w_(world.impl()), query_(world, data, objects), options_(options) {}

  SegmentCheck run(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const CollisionRequest& request);

 private:
  void placeAt(double f) {
    query_.place(*a_ + f * (*b_ - *a_));
    ++result_.configurations;
  }
  std::vector<fcl::AABBd> movingBoxes() const;
  void addPairs(const Eigen::VectorXd& dq, const CollisionRequest& request, const std::vector<fcl::AABBd>& at_a,
                const std::vector<fcl::AABBd>& at_b);
  // A lower bound on a pair's clearance where the bodies stand now, the box distance when that
  // reaches `enough`; negative when they are in collision.
  double clearance(const Pair& p, double enough);
  bool collision(const Pair& p, double f) {
    result_.free = false;
    result_.pair = {*p.name_a, *p.name_b};
    result_.at = f;
    return false;
  }
  bool bisect(std::deque<Piece>& pieces);

  const CollisionWorld::Impl& w_;
  Query query_;
  const SegmentCheckOptions& options_;
  const Eigen::VectorXd* a_ = nullptr;
  const Eigen::VectorXd* b_ = nullptr;
  std::vector<Pair> pairs_;
  SegmentCheck result_;
};

// The boxes of the robot's shapes, then of the movable shapes (as checked against the robot),
// then of their copies checked against the cell, where they stand now.
std::vector<fcl::AABBd> SegmentProof::movingBoxes() const {
  std::vector<fcl::AABBd> boxes;
  const auto& robot = query_.robotObjects();
  for (const auto& o : robot) boxes.push_back(o->getAABB());
  for (const auto& m : query_.movable()) boxes.push_back(m.object->getAABB());
  for (const auto& m : query_.movable()) boxes.push_back(m.against_cell->getAABB());
  return boxes;
}

void SegmentProof::addPairs(const Eigen::VectorXd& dq, const CollisionRequest& request,
                            const std::vector<fcl::AABBd>& at_a, const std::vector<fcl::AABBd>& at_b) {
  const auto& robot = query_.robotObjects();
  const std::size_t nr = robot.size(), nm = query_.movable().size();
  std::vector<double> travel(nr + nm);  // of each robot and movable shape in the root frame
  for (std::size_t i = 0; i < nr; ++i) travel[i] = w_.shape_weights[i].dot(dq);
  // A held shape's reach from its link's origin, and its travel; a resting one does not move.
  std::vector<double> reach(nm, 0.0);
  for (std::size_t k = 0; k < nm; ++k) {
    const auto& m = query_.movable()[k];
    const MovableObject& object = query_.objects()[m.owner];
    if (!object.attached_to) continue;
    reach[k] = reachFromLink(object, *m.shape);
    travel[nr + k] = w_.bound.travel(*object.attached_to, reach[k], dq);
  }
  result_.fastest = travel.empty() ? 0.0 : *std::max_element(travel.begin(), travel.end());
  const auto shapeReach = [&](std::size_t i) {
    return w_.robot_shapes[i].shape.centre.norm() + w_.robot_shapes[i].shape.radius;
  };
  if (request.self) {
    for (std::size_t p = 0; p < w_.self_pairs.size(); ++p) {
      const auto [i, j] = w_.self_pairs[p];
      pairs_.push_back(
          {robot[i].get(), robot[j].get(), w_.self_pair_weights[p].dot(dq), &query_.linkName(i), &query_.linkName(j)});
    }
  }
  // Against the cell, which stands still: only the cell's shapes the body's sweep can reach, the
  // sweep being within half its travel of where it starts or of where it ends.
  const auto againstCell = [&](fcl::CollisionObjectd* body, std::size_t box, double t, const std::string& name) {
    const fcl::AABBd from = grown(at_a[box], 0.5 * t), to = grown(at_b[box], 0.5 * t);
    for (std::size_t e = 0; e < w_.environment_shapes.size(); ++e) {
      const fcl::AABBd& cell = w_.environment_shapes[e]->getAABB();
      if (!cell.overlap(from) && !cell.overlap(to)) continue;
      pairs_.push_back({body, w_.environment_shapes[e].get(), t, &name, &query_.environmentName(e)});
    }
  };
  if (request.environment) {
    for (std::size_t i = 0; i < nr; ++i) againstCell(robot[i].get(), i, travel[i], query_.linkName(i));
  }
  for (std::size_t k = 0; k < nm; ++k) {
    const auto& m = query_.movable()[k];
    const MovableObject& object = query_.objects()[m.owner];
    for (std::size_t i = 0; i < nr; ++i) {
      if (!query_.checksAgainstLink(m, i)) continue;
      const double t = object.attached_to ? w_.bound.relativeTravel(*object.attached_to, reach[k],
                                                                    w_.robot_shapes[i].link, shapeReach(i), dq)
                                          : travel[i];
      pairs_.push_back({m.object, robot[i].get(), t, &object.name, &query_.linkName(i)});
    }
    if (request.environment && object.check_environment)
      againstCell(m.against_cell, nr + nm + k, travel[nr + k], object.name);
  }
}

double SegmentProof::clearance(const Pair& p, double enough) {
  const double box = p.a->getAABB().distance(p.b->getAABB());
  if (box >= enough && box > 0.0) return box;
  ++result_.distance_queries;
  static const fcl::DistanceRequestd request;
  fcl::DistanceResultd r;
  fcl::distance(p.a, p.b, request, r);
  const double d = r.min_distance - options_.distance_margin;
  if (d > 0.0) return std::max(d, box);
  // Within the solver's tolerance, or overlapping (FCL then reports 0 or less): the collision
  // test decides between touching and in collision.
  return inContact(*p.a, *p.b) ? -1.0 : 0.0;
}

SegmentCheck SegmentProof::run(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const CollisionRequest& request) {
  a_ = &a;
  b_ = &b;
  const Eigen::VectorXd dq = (b - a).cwiseAbs();
  placeAt(1.0);
  const std::vector<fcl::AABBd> at_b = movingBoxes();
  placeAt(0.0);
  addPairs(dq, request, movingBoxes(), at_b);
  // Where they stand at a: pairs that do not move relative to each other need only this.
  Piece whole{0.0, 1.0, {}, {}, {}};
  for (std::uint32_t p = 0; p < pairs_.size(); ++p) {
    const double c = clearance(pairs_[p], pairs_[p].travel);
    if (c < 0.0) return collision(pairs_[p], 0.0), result_;
    if (pairs_[p].travel <= 0.0 || c > pairs_[p].travel) continue;
    whole.pairs.push_back(p);
    whole.clear0.push_back(c);
  }
  if (whole.pairs.empty()) return result_;
  placeAt(1.0);
  std::vector<std::uint32_t> open;
  std::vector<double> clear0;
  for (std::size_t k = 0; k < whole.pairs.size(); ++k) {
    const Pair& p = pairs_[whole.pairs[k]];
    const double c = clearance(p, p.travel);
    if (c < 0.0) return collision(p, 1.0), result_;
    if (whole.clear0[k] + c > p.travel) continue;
    open.push_back(whole.pairs[k]);
    clear0.push_back(whole.clear0[k]);
    whole.clear1.push_back(c);
  }
  std::deque<Piece> pieces;
  pieces.push_back({0.0, 1.0, std::move(open), std::move(clear0), std::move(whole.clear1)});
  bisect(pieces);
  return result_;
}

// Coarse to fine (breadth first): a collision is found at the middle of the segment before its
// quarters are looked at, as the planner's straight lines most often collide somewhere inside.
bool SegmentProof::bisect(std::deque<Piece>& pieces) {
  while (!pieces.empty()) {
    Piece piece = std::move(pieces.front());
    pieces.pop_front();
    if (piece.pairs.empty()) continue;
    const double fm = 0.5 * (piece.f0 + piece.f1), half = 0.5 * (piece.f1 - piece.f0);
    placeAt(fm);
    Piece left{piece.f0, fm, {}, {}, {}}, right{fm, piece.f1, {}, {}, {}};
    for (std::size_t k = 0; k < piece.pairs.size(); ++k) {
      const Pair& p = pairs_[piece.pairs[k]];
      const double travel = p.travel * half;  // over each half
      const double c = clearance(p, travel);
      if (c < 0.0) return collision(p, fm);
      const auto keep = [&](Piece& child, double c0, double c1) {
        if (c0 + c1 > travel) return;
        if (travel <= options_.unproved_step) {
          ++result_.unproved;
          return;
        }
        child.pairs.push_back(piece.pairs[k]);
        child.clear0.push_back(c0);
        child.clear1.push_back(c1);
      };
      keep(left, piece.clear0[k], c);
      keep(right, c, piece.clear1[k]);
    }
    pieces.push_back(std::move(left));
    pieces.push_back(std::move(right));
  }
  return true;
}

}  // namespace

double fastestPoint(const CollisionWorld& world, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                    const std::vector<MovableObject>& objects) {
  const Eigen::VectorXd dq = (b - a).cwiseAbs();
  double fastest = world.motionBound().fastestPoint(a, b);
  for (const auto& object : objects) {
    if (!object.attached_to) continue;
    for (const auto& shape : object.geometry.impl().shapes)
      fastest = std::max(fastest, world.motionBound().travel(*object.attached_to, reachFromLink(object, shape), dq));
  }
  return fastest;
}

SegmentCheck checkSegment(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& a,
                          const Eigen::VectorXd& b, const std::vector<MovableObject>& objects,
                          const CollisionRequest& request, const SegmentCheckOptions& options) {
  return SegmentProof(world, data, objects, options).run(a, b, request);
}

}  // namespace cellplan::geometry
