#include "frame_sequence.hpp"

#include <fmt/core.h>

#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>

#include "common/arguments.hpp"
#include "common/frame_sequence_report.hpp"
#include "sortboth/frame_writer.hpp"
#include "sortboth/sortboth.hpp"

namespace sb::cli {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string overlayPath(const std::string& framePath) {
  const std::filesystem::path p(framePath);
  return (p.parent_path() / (p.stem().string() + "_overlay.png")).string();
}

}  // namespace

RunSummary renderSequence(const SequenceOptions& o, const CameraPath& path, const Scene& scene,
                          const FrameSource& source) {
  const FrameSize size = parseSize(o.size);
  std::ofstream stats = openStatsFile(o.stats, o.resume);
  if (o.resume) {  // what an interrupted run left half-written never became a frame
    std::vector<std::filesystem::path> files;
    for (uint32_t f = 0; f < o.frames; ++f) {
      files.push_back(frameFileName(o.out, f));
      files.push_back(overlayPath(files.back()));
    }
    if (const size_t removed = removeUnfinishedWrites(files))
      fmt::print(stderr, "sortboth-viewer: --resume removed {} unfinished writes\n", removed);
  }
  // --resume: frames are written atomically, so a frame file that exists is complete.
  const auto done = [](const std::string& file) {
    return std::filesystem::is_regular_file(file) && std::filesystem::file_size(file) > 0;
  };
  std::vector<uint32_t> toRender;
  for (uint32_t f = 0; f < o.frames; ++f) {
    if (o.resume && done(frameFileName(o.out, f)) && (!o.overlay || done(overlayPath(frameFileName(o.out, f)))))
      continue;
    toRender.push_back(f);
  }
  FrameWriter writer;
  RunSummary run;
  run.skipped = o.frames - uint32_t(toRender.size());
  const auto start = Clock::now();
  std::deque<std::pair<uint32_t, Clock::time_point>> inFlight;  // frame number, when its camera was given
  std::optional<Clock::time_point> lastCollected;
  const auto collectOne = [&] {
    ClusterFrame frame = source.collect();
    const auto [f, submitted] = inFlight.front();
    inFlight.pop_front();
    const std::string file = frameFileName(o.out, f);
    if (frame.overlay) writer.push(overlayPath(file), std::move(*frame.overlay));
    writer.push(file, std::move(frame.image));
    run.frameMs.push_back(msSince(submitted));
    if (lastCollected) run.intervalMs.push_back(msSince(*lastCollected));
    lastCollected = Clock::now();
    frame.stats.frame = f;
    frame.stats.frameMs = run.frameMs.back();
    if (stats) stats << frameStatsJson(frame.stats) << "\n";
    printProgress(uint32_t(run.frameMs.size()), uint32_t(toRender.size()), start);
    run.last = std::move(frame.stats);
  };
  for (uint32_t f : toRender) {
    inFlight.emplace_back(f, Clock::now());
    source.submit(path.at(scene, f, o.frames, float(size.width) / float(size.height)),
                  FrameRequest{.width = size.width, .height = size.height, .overlay = o.overlay});
    if (inFlight.size() == source.depth) collectOne();
  }
  while (!inFlight.empty()) collectOne();
  writer.finish();
  return run;
}

}  // namespace sb::cli
