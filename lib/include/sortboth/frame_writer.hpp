#pragma once
// sb::FrameWriter: writes a sequence of images on a thread of its own, so encoding a frame
// (slow for EXR; docs/performance.md, "Renderer") overlaps rendering the next one.
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "sortboth/image.hpp"

namespace sb {

/// Owns one writer thread. Images are written with writeImage (atomically, folders
/// created); at most `maxWaiting` wait. The first write error is rethrown by push() or
/// finish(); the destructor writes what is queued and swallows errors.
class FrameWriter {
 public:
  explicit FrameWriter(size_t maxWaiting = 2);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// Queues image for path; blocks while maxWaiting images wait.
  void push(std::string path, Image image);
  /// Waits until every queued image is written.
  void finish();

 private:
  void loop();

  size_t maxWaiting_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<std::string, Image>> queue_;
  bool done_ = false, busy_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the rest exists
};

}  // namespace sb
