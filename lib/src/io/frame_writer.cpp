// FrameWriter: a queue of (path, image) drained by one thread.
#include "sortboth/frame_writer.hpp"

#include <filesystem>

#include "sortboth/image_io.hpp"

namespace sb {

FrameWriter::FrameWriter(size_t maxWaiting)
    : maxWaiting_(std::max<size_t>(maxWaiting, 1)), thread_([this] { loop(); }) {}

FrameWriter::~FrameWriter() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void FrameWriter::push(std::string path, Image image) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < maxWaiting_ || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.emplace_back(std::move(path), std::move(image));
  changed_.notify_all();
}

void FrameWriter::finish() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  if (error_) std::rethrow_exception(error_);
}

void FrameWriter::loop() {
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return done_ || !queue_.empty(); });
    if (queue_.empty()) return;
    auto [path, image] = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    std::exception_ptr failure;
    try {
      const std::filesystem::path folder = std::filesystem::path(path).parent_path();
      if (!folder.empty()) std::filesystem::create_directories(folder);
      writeImage(path, image);
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    if (failure && !error_) error_ = failure;
    busy_ = false;
    changed_.notify_all();
  }
}

}  // namespace sb
