#pragma once
// The perception module's interface. Perceiving (PCL, OpenCV, OctoMap, CGAL) is built as a module
// of its own (perception_module.cpp), loaded with dlopen by perceive() and writePerceivedCell()
// the first time a command calls them (geometry/module_loader.h says why). Both sides include this
// header; it speaks the public types of perception/perceive.h only.
#include <filesystem>

#include "perception/model_registration.h"
#include "perception/perceive.h"

namespace cellplan::perception {

// The stage itself, in the module (perceive.cpp); perceive() and writePerceivedCell() call these
// through the module's table.
PerceivedCell perceiveInModule(const Dataset& dataset, const PerceptionOptions& options, const Progress& progress);
void writePerceivedCellInModule(const PerceivedCell& cell, const std::filesystem::path& dir);
ModelFit registerModelInModule(const geometry::TriangleMesh& model, const PointCloud& cloud,
                               const geometry::PerceivedObject& object, const OccupancyMap* seen,
                               const RegistrationOptions& options);

struct PerceptionModule {
  int version;
  PerceivedCell (*perceive)(const Dataset& dataset, const PerceptionOptions& options, const Progress& progress);
  void (*writePerceivedCell)(const PerceivedCell& cell, const std::filesystem::path& dir);
  ModelFit (*registerModel)(const geometry::TriangleMesh& model, const PointCloud& cloud,
                            const geometry::PerceivedObject& object, const OccupancyMap* seen,
                            const RegistrationOptions& options);
};
// Raised when PerceptionModule or a type it passes changes, so that a stale module is refused.
constexpr int kPerceptionModuleVersion = 2;

}  // namespace cellplan::perception

extern "C" const cellplan::perception::PerceptionModule* cellplan_perception_module();
