#pragma once
// OMPL's random draws made reproducible: every generator a planner uses seeded from the request,
// so that the same request gives the same path in one process or two, whatever ran before it.
// Shared by the project's OMPL planners (motion_planner.cpp, closed_chain_edge_planner.cpp).

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cstdint>
#include <mutex>
#include <random>

namespace cellplan::planning {

// OMPL's process-wide seed, fixed, for any generator not seeded below: then two processes given
// the same request plan the same path.
inline void quietOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    ompl::RNG::setSeed(1);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  });
}

// OMPL draws from process-wide seeds unless each generator is given its own: the planner's, the
// state sampler's and the shortcutter's are all seeded from the request, so that the same request
// gives the same path in one process or two, whatever was planned before it.
inline std::uint_fast32_t localSeed(std::uint64_t seed, std::uint64_t salt) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(salt)};
  std::uint32_t out[1];
  sequence.generate(out, out + 1);
  return out[0];
}

class SeededSampler : public ompl::base::RealVectorStateSampler {
 public:
  SeededSampler(const ompl::base::StateSpace* space, std::uint_fast32_t seed)
      : ompl::base::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier : public ompl::geometric::PathSimplifier {
 public:
  SeededSimplifier(const ompl::base::SpaceInformationPtr& si, std::uint64_t seed)
      : ompl::geometric::PathSimplifier(si) {
    rng_.setLocalSeed(localSeed(seed, 3));
  }
};

}  // namespace cellplan::planning
