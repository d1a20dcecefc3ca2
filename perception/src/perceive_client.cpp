// perceive() and writePerceivedCell() as every front end calls them: through the perception module
// (perception/module/perception_module.h), so that only the commands that perceive load PCL.
#include "../module/perception_module.h"
#include "geometry/module_loader.h"

namespace cellplan::perception {
namespace {

const PerceptionModule& perceptionModule() {
  return geometry::loadModule<PerceptionModule>(CELLPLAN_PERCEPTION_MODULE, "cellplan_perception_module",
                                                kPerceptionModuleVersion);
}

}  // namespace

PerceivedCell perceive(const Dataset& dataset, const PerceptionOptions& options, const Progress& progress) {
  return perceptionModule().perceive(dataset, options, progress);
}

void writePerceivedCell(const PerceivedCell& cell, const std::filesystem::path& dir) {
  perceptionModule().writePerceivedCell(cell, dir);
}

ModelFit registerModel(const geometry::TriangleMesh& model, const PointCloud& cloud,
                       const geometry::PerceivedObject& object, const OccupancyMap* seen,
                       const RegistrationOptions& options) {
  return perceptionModule().registerModel(model, cloud, object, seen, options);
}

void loadPerception() { perceptionModule(); }

}  // namespace cellplan::perception
