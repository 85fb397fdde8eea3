#include "orchard_plugins/dwa/result.h"

namespace orchard_plugins {

const char* dwaModeName(DWAMode m) {
  switch (m) {
    case DWAMode::kNormal: return "normal";
    case DWAMode::kWarn: return "warn";
    case DWAMode::kStop: return "stop";
    case DWAMode::kEscape: return "escape";
    case DWAMode::kReplan: return "replan";
    case DWAMode::kRotate: return "rotate";
    case DWAMode::kGoalReached: return "goal_reached";
    case DWAMode::kNoValidCommand: return "no_valid_command";
  }
  return "unknown";
}

}  // namespace orchard_plugins
