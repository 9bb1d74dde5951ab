// ShutdownSignals: the signals blocked in every thread, one thread in sigwait. SIGUSR2
// sent to that thread alone wakes it to end.
#include "sortboth/shutdown_signals.hpp"

#include <pthread.h>

#include <condition_variable>
#include <csignal>
#include <mutex>
#include <thread>

namespace sb {

struct ShutdownSignals::Impl {
  sigset_t set{};
  std::mutex mutex;
  std::condition_variable idle;
  std::function<void(int)> handler;
  bool handled = false, ending = false, running = false;
  std::thread thread;

  void wait() {
    while (true) {
      int signal = 0;
      if (sigwait(&set, &signal) != 0) continue;
      std::function<void(int)> run;
      {
        std::lock_guard lock(mutex);
        if (ending) return;
        if (signal == SIGUSR2) continue;
        if (handler && !handled) {
          handled = true;
          running = true;
          run = handler;
        }
      }
      if (run) {
        run(signal);
        std::lock_guard lock(mutex);
        running = false;
        idle.notify_all();
        continue;
      }
      // No handler, or a second signal: what it would have done without us.
      std::signal(signal, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, signal);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      std::raise(signal);
    }
  }
};

ShutdownSignals::ShutdownSignals() : impl_(std::make_unique<Impl>()) {
  sigemptyset(&impl_->set);
  sigaddset(&impl_->set, SIGINT);
  sigaddset(&impl_->set, SIGTERM);
  sigaddset(&impl_->set, SIGUSR2);
  pthread_sigmask(SIG_BLOCK, &impl_->set, nullptr);
  impl_->thread = std::thread([impl = impl_.get()] { impl->wait(); });
}

ShutdownSignals::~ShutdownSignals() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->ending = true;
  }
  pthread_kill(impl_->thread.native_handle(), SIGUSR2);
  impl_->thread.join();
}

void ShutdownSignals::onSignal(std::function<void(int)> handler) {
  std::unique_lock lock(impl_->mutex);
  impl_->idle.wait(lock, [&] { return !impl_->running; });  // what the old handler uses may go once we return
  impl_->handler = std::move(handler);
}

}  // namespace sb
