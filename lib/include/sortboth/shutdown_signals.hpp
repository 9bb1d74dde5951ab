#pragma once
// sb::ShutdownSignals: SIGINT and SIGTERM delivered to a callback on a thread of its own,
// so a long-running host (the live viewer) can end its frame and close every rank.
#include <functional>
#include <memory>

namespace sb {

/// Construct it first in main(), before any other thread starts (MPI's too): threads
/// inherit the blocked signals, and only this one waits for them. Until onSignal() is
/// given a handler, a signal has its default effect; a second one always has.
class ShutdownSignals {
 public:
  ShutdownSignals();
  ~ShutdownSignals();
  ShutdownSignals(const ShutdownSignals&) = delete;
  ShutdownSignals& operator=(const ShutdownSignals&) = delete;

  /// Thread-safe. handler(signal number) runs on the signal thread, at most once; a handler
  /// that is running when this is called has returned when this returns.
  void onSignal(std::function<void(int)> handler);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb
