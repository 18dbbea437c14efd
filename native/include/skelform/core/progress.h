// Progress reporting and cooperative cancellation for long operations (the OpenVDB
// "interrupter" idea): stages call Progress::update at phase boundaries and inside long
// loops; a cancelled token makes update() throw CancelledError, so every stage unwinds with
// RAII and no partial result escapes.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "skelform/core/errors.h"

namespace skelform {

// Set from any thread; read by the worker. Cheap to poll.
class CancelToken {
 public:
  void cancel() { flag_.store(true, std::memory_order_relaxed); }
  void reset() { flag_.store(false, std::memory_order_relaxed); }
  bool is_cancelled() const { return flag_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> flag_{false};
};

// Non-owning bundle passed (by const reference) to every long operation. Both members are
// optional. The callback runs on the worker thread; the Python binding re-acquires the GIL
// inside it.
struct Progress {
  // stage: short stable name ("voxelize", "thin", ...); fraction in [0, 1] within that stage.
  std::function<void(const std::string& stage, double fraction)> callback;
  const CancelToken* cancel = nullptr;

  bool is_cancelled() const { return cancel != nullptr && cancel->is_cancelled(); }

  // Throws CancelledError when cancelled, otherwise forwards to the callback.
  void update(const std::string& stage, double fraction) const {
    if (is_cancelled()) throw CancelledError();
    if (callback) callback(stage, fraction);
  }

  // Cheap check for hot loops: throws only when cancelled, never calls the callback.
  void check_cancel() const {
    if (is_cancelled()) throw CancelledError();
  }
};

}  // namespace skelform
