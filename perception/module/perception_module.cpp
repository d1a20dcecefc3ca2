// The perception module's one export (perception_module.h).
#include "perception_module.h"

extern "C" __attribute__((visibility("default"))) const cellplan::perception::PerceptionModule*
cellplan_perception_module() {
  static const cellplan::perception::PerceptionModule table{
      cellplan::perception::kPerceptionModuleVersion, &cellplan::perception::perceiveInModule,
      &cellplan::perception::writePerceivedCellInModule, &cellplan::perception::registerModelInModule};
  return &table;
}
