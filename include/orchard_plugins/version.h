// Version of the core, kept equal to package.xml and pyproject.toml by a test.
#pragma once

namespace orchard_plugins {
const char* version();
}  // namespace orchard_plugins
