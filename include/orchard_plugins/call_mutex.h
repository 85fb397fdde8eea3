// A mutex member that keeps its owner copyable: callers that share one object between threads
// (the Python bindings) hold it for each call. The core's algorithms do not lock by themselves.
#pragma once

#include <mutex>

namespace orchard_plugins {

/// A std::mutex whose copy is a new, unlocked mutex (copying an object never copies a lock).
struct CallMutex {
  CallMutex() = default;
  CallMutex(const CallMutex&) {}
  CallMutex& operator=(const CallMutex&) { return *this; }
  mutable std::mutex m;
};

}  // namespace orchard_plugins
