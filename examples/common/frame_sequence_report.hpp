#pragma once
// What a tool that renders a frame sequence tells its user: progress on stderr, a summary
// table at the end, and the --stats file it writes.
#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "sortboth/frame_stats.hpp"

namespace sb::cli {

/// "frame 3/20  5.1 fps  ETA 3 s" on stderr, rewritten in place; a newline after the last.
void printProgress(uint32_t done, uint32_t total, std::chrono::steady_clock::time_point start);
/// The end-of-run table: frames, first frame ms (shader compilation, first-touch memory)
/// apart from the median and max of the rest, and fps: from the median frame, or from the
/// median interval between finished frames when given (pipelined frames overlap).
void printFrameSummary(const std::vector<double>& frameMs, const std::vector<double>& intervalMs = {});
/// "memory: rank 0 ... MB; render ranks: scene ... MB + buffers ... MB, peak RSS ... MB
/// (largest)" from a frame's stats.
void printMemorySummary(const FrameStats& stats);
/// The stats file (its folder created, appended to when asked), or a closed stream for an
/// empty path; throws sb::Error(Io) when it cannot be written.
std::ofstream openStatsFile(const std::string& path, bool append);
/// Where the nodes merged layers in a frame: "cpu", "gpu", "auto" (still timing), or a mix.
std::string compositeDevices(const FrameStats& stats);

}  // namespace sb::cli
