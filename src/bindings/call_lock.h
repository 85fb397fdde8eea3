// Thread safety of the bound classes: every method of a shared C++ object (ImprovedAStar,
// ImprovedDWA, ObstacleTracker, DistanceField, the two protocol decoders) runs under that
// object's own callMutex(), so concurrent calls on one object from Python threads are
// serialised (never interleaved) while separate objects run in parallel with the GIL released.
// The lock is taken after the GIL is released, and dropped before it is taken back, so a
// thread waiting for the object never holds the GIL.
#pragma once

#include <pybind11/pybind11.h>

#include <mutex>
#include <utility>

namespace orchard_plugins {
namespace bindings {

/// Runs f() without the GIL and under obj.callMutex().
template <class T, class F>
auto lockedNoGil(const T& obj, F&& f) {
  pybind11::gil_scoped_release nogil;
  std::lock_guard<std::mutex> lock(obj.callMutex());
  return f();
}

/// A method `(self.*fn)(args...)` wrapped to run without the GIL under self's callMutex() (for
/// short calls too: waiting for a long call on the same object must not hold the GIL). The
/// result is returned by value (a copy, never a reference into the object).
template <class T, class R, class... A>
auto lockedMethod(R (T::*fn)(A...) const) {
  return [fn](const T& self, A... args) {
    using V = std::decay_t<R>;
    return lockedNoGil(self, [&]() -> V { return (self.*fn)(args...); });
  };
}
template <class T, class R, class... A>
auto lockedMethod(R (T::*fn)(A...)) {
  return [fn](T& self, A... args) {
    using V = std::decay_t<R>;
    return lockedNoGil(self, [&]() -> V { return (self.*fn)(args...); });
  };
}

}  // namespace bindings
}  // namespace orchard_plugins
