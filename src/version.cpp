#include "orchard_plugins/version.h"

namespace orchard_plugins {
const char* version() { return "0.1.0"; }
}  // namespace orchard_plugins
