// The common part of every schedule: checks, depth order, timing, the gather, the
// registry, and the C++ reference.
#include <algorithm>
#include <cstring>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "composite/active_pixels.hpp"
#include "composite/layer_rows.hpp"
#include "sortboth/error.hpp"
#include "support/stopwatch.hpp"

namespace sb {
namespace detail {
std::unique_ptr<CompositingSchedule> makeSerialSchedule();
std::unique_ptr<CompositingSchedule> makeDirectSendSchedule();
std::unique_ptr<CompositingSchedule> makeIlcaSchedule();
std::unique_ptr<CompositingSchedule> makeBinarySwapSchedule();
std::unique_ptr<CompositingSchedule> makeRingSchedule();
std::unique_ptr<CompositingSchedule> makeRadixKSchedule(std::vector<uint32_t> k);
}  // namespace detail

namespace {

// The gather header's row count carries this bit when the rows come as active-pixel runs.
constexpr uint32_t kRunsFlag = 0x80000000u;

// Whether at most half of every 16th row's pixels are active: then the runs are the
// smaller message, and finding them costs less than moving the empty pixels.
bool mostlyEmpty(const Image& strip) {
  const uint32_t bpp = bytesPerPixel(strip.format());
  uint64_t sampled = 0, active = 0;
  for (uint32_t y = 0; y < strip.height(); y += 16) {
    const uint8_t* row = strip.pixel(0, y);
    for (uint32_t x = 0; x < strip.width(); ++x) {
      const uint8_t* p = row + uint64_t{x} * bpp;
      bool any = false;
      for (uint32_t b = 0; b < bpp; ++b) any |= p[b] != 0;
      active += any ? 1 : 0;
    }
    sampled += strip.width();
  }
  return active * 2 <= sampled;
}

constexpr int kGatherHeaderTag = 9000;
constexpr int kGatherDataTag = 9001;
using Clock = std::chrono::steady_clock;

using detail::msSince;

}  // namespace

std::pair<uint32_t, uint32_t> stripRows(uint32_t height, uint32_t strips, uint32_t s) {
  const auto first = static_cast<uint32_t>(uint64_t{height} * s / strips);
  const auto end = static_cast<uint32_t>(uint64_t{height} * (s + 1) / strips);
  return {first, end};
}

Image compositeReference(const std::vector<Image>& layersFrontToBack, CompositeMode mode) {
  return mode == CompositeMode::Over ? compositeBackToFront(layersFrontToBack) : compositeByDepth(layersFrontToBack);
}

namespace {

// The ranks front to back (job.rankAtPosition, or rank order), checked to be a
// permutation, after the job's other checks.
std::vector<int> checkedOrder(const Transport& transport, const CompositeJob& job) {
  if (!job.layer || job.layer->pixelCount() == 0)
    throw Error(ErrorCode::InvalidArgument, "composite: rank has no layer");
  if (job.mode == CompositeMode::Depth && !job.layer->hasDepth()) {
    throw Error(ErrorCode::InvalidArgument, "composite: depth mode needs layers with depth");
  }
  const int n = transport.size();
  std::vector<int> order = job.rankAtPosition;
  if (order.empty()) {
    for (int r = 0; r < n; ++r) order.push_back(r);
  }
  std::vector<char> seen(static_cast<size_t>(n), 0);
  if (static_cast<int>(order.size()) != n)
    throw Error(ErrorCode::InvalidArgument, "composite: depth order must list every rank");
  for (int r : order) {
    if (r < 0 || r >= n || seen[size_t(r)])
      throw Error(ErrorCode::InvalidArgument, "composite: depth order is not a permutation");
    seen[size_t(r)] = 1;
  }
  if (job.gatherRank >= n) throw Error(ErrorCode::InvalidArgument, "composite: gather rank out of range");
  return order;
}

// A rank's part of the gather: its rows' header, then the rows, in sparse jobs as their
// active-pixel runs (colour only) unless most pixels are active.
void sendStrip(Transport& transport, const CompositeJob& job, const CompositeResult& result) {
  const uint32_t rows = result.strip ? result.strip->height() : 0;
  const bool asRuns = rows > 0 && job.sparse && mostlyEmpty(*result.strip);
  const uint32_t header[2] = {result.firstRow, rows | (asRuns ? kRunsFlag : 0)};
  transport.send(job.gatherRank, kGatherHeaderTag, {reinterpret_cast<const uint8_t*>(header), sizeof header});
  if (asRuns) {
    const Image& strip = *result.strip;
    transport.sendOwned(
        job.gatherRank, kGatherDataTag,
        detail::encodeActivePixels(strip.bytes().data(), nullptr, strip.pixelCount(), bytesPerPixel(strip.format())));
  } else if (rows > 0) {
    transport.send(job.gatherRank, kGatherDataTag, result.strip->bytes());  // straight from the strip
  }
}

// Rank r's strip into its rows of image; returns the rows [first, end) it wrote.
std::pair<uint32_t, uint32_t> receiveStrip(Transport& transport, int r, Image& image) {
  uint32_t header[2];
  transport.recv(r, kGatherHeaderTag, {reinterpret_cast<uint8_t*>(header), sizeof header});
  const bool asRuns = (header[1] & kRunsFlag) != 0;
  header[1] &= ~kRunsFlag;
  if (header[1] == 0) return {0, 0};
  if (uint64_t{header[0]} + header[1] > image.height()) {
    throw Error(ErrorCode::Transport, "composite: rank " + std::to_string(r) + " reported rows outside the image");
  }
  const uint64_t rowBytes = image.rowBytes();
  const std::span<uint8_t> rowsOf =
      image.bytes().subspan(uint64_t{header[0]} * rowBytes, uint64_t{header[1]} * rowBytes);
  if (asRuns) {
    const uint32_t bpp = bytesPerPixel(image.format());
    uint64_t done = 0;  // pixels of these rows written so far
    detail::forEachActiveRun(transport.recvMessage(r, kGatherDataTag), uint64_t{header[1]} * image.width(), bpp, false,
                             [&](const detail::ActiveRun& run) {
                               std::memset(rowsOf.data() + done * bpp, 0, (run.pixel - done) * bpp);
                               if (run.count > 0)
                                 std::memcpy(rowsOf.data() + run.pixel * bpp, run.colour, run.count * bpp);
                               done = run.pixel + run.count;
                             });
    std::memset(rowsOf.data() + done * bpp, 0, rowsOf.size() - done * bpp);
  } else {
    transport.recv(r, kGatherDataTag, rowsOf);  // strips are whole rows: straight into the image
  }
  return {header[0], header[0] + header[1]};
}

// The gather rank's part: its own strip and every other rank's, in the order they arrive.
// Not cleared first: every row is written once (a strip's active runs with the empty
// pixels between them), and rows no strip reported are cleared at the end.
Image gatherStrips(Transport& transport, const Image& layer, const CompositeResult& result) {
  Image image = Image::unfilled(layer.width(), layer.height(), layer.format());
  const uint64_t rowBytes = image.rowBytes();
  const uint32_t rows = result.strip ? result.strip->height() : 0;
  std::vector<std::pair<uint32_t, uint32_t>> written;  // [first, end) rows
  if (rows > 0) {                                      // colour only: the gathered tile has no depth
    std::memcpy(image.bytes().data() + uint64_t{result.firstRow} * rowBytes, result.strip->bytes().data(),
                uint64_t{rows} * rowBytes);
    written.emplace_back(result.firstRow, result.firstRow + rows);
  }
  std::vector<int> waiting;
  for (int r = 0; r < transport.size(); ++r)
    if (r != transport.rank()) waiting.push_back(r);
  while (!waiting.empty()) {
    const int r = transport.waitForFirst(waiting, kGatherHeaderTag);
    waiting.erase(std::find(waiting.begin(), waiting.end(), r));
    const auto rowsOfR = receiveStrip(transport, r, image);
    if (rowsOfR.second > rowsOfR.first) written.push_back(rowsOfR);
  }
  std::sort(written.begin(), written.end());
  uint32_t cleared = 0;  // rows before this are written or cleared
  written.emplace_back(layer.height(), layer.height());
  for (const auto& [first, end] : written) {
    if (first > cleared)
      std::memset(image.bytes().data() + uint64_t{cleared} * rowBytes, 0, uint64_t{first - cleared} * rowBytes);
    cleared = std::max(cleared, end);
  }
  return image;
}

}  // namespace

CompositeResult CompositingSchedule::run(Transport& transport, const CompositeJob& job) {
  const std::vector<int> order = checkedOrder(transport, job);
  checkScheduleCanRun(name(), job);
  const auto start = Clock::now();
  CompositeResult result = compose(transport, job, order);
  result.compositeMs = msSince(start);
  transport.note(kStripsFinished);
  if (job.gatherRank < 0) return result;
  const auto gatherStart = Clock::now();
  if (transport.rank() != job.gatherRank) {
    sendStrip(transport, job, result);
  } else {
    result.image = gatherStrips(transport, *job.layer, result);
  }
  result.gatherMs = msSince(gatherStart);
  return result;
}

namespace {

struct Entry {
  ScheduleInfo info;
  std::unique_ptr<CompositingSchedule> (*make)();
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table{
      {{"serial", {}}, detail::makeSerialSchedule},
      {{"direct-send", {.balancedRows = true}}, detail::makeDirectSendSchedule},
      {{"ilca", {.balancedRows = true}}, detail::makeIlcaSchedule},
      {{"binary-swap", {}}, detail::makeBinarySwapSchedule},
      {{"ring", {}}, detail::makeRingSchedule},
      {{"radix-k", {}}, [] { return detail::makeRadixKSchedule({}); }},
  };
  return table;
}

const Entry* find(const std::string& name) {
  for (const Entry& e : entries())
    if (e.info.name == name) return &e;
  return nullptr;
}

std::string namesWith(bool (*has)(const ScheduleCapabilities&)) {
  std::string names;
  for (const Entry& e : entries())
    if (has(e.info.capabilities)) names += (names.empty() ? "" : ", ") + e.info.name;
  return names;
}

}  // namespace

const std::vector<ScheduleInfo>& scheduleRegistry() {
  static const std::vector<ScheduleInfo> infos = [] {
    std::vector<ScheduleInfo> out;
    for (const Entry& e : entries()) out.push_back(e.info);
    return out;
  }();
  return infos;
}

std::vector<std::string> scheduleNames() {
  std::vector<std::string> names;
  for (const Entry& e : entries()) names.push_back(e.info.name);
  return names;
}

ScheduleCapabilities CompositingSchedule::capabilities() const {
  const Entry* e = find(name());
  return e ? e->info.capabilities : ScheduleCapabilities{};
}

void checkScheduleCanRun(const std::string& schedule, const CompositeJob& job) {
  const Entry* e = find(schedule);
  if (!e)
    throw Error(ErrorCode::InvalidArgument, "unknown schedule '" + schedule + "' (known: " +
                                                namesWith([](const ScheduleCapabilities&) { return true; }) + ")");
  const ScheduleCapabilities& can = e->info.capabilities;
  if (job.sparse && !can.sparsePieces)
    throw Error(ErrorCode::InvalidArgument, "schedule " + schedule + " cannot send sparse pieces");
  if (job.mode == CompositeMode::Depth && !can.depthMode) {
    throw Error(ErrorCode::InvalidArgument, "schedule " + schedule + " cannot composite by depth");
  }
  if (job.balanceRows && !can.balancedRows) {
    throw Error(ErrorCode::InvalidArgument,
                "schedule " + schedule + " cannot balance its strips by active pixels (these can: " +
                    namesWith([](const ScheduleCapabilities& c) { return c.balancedRows; }) + ")");
  }
  if (job.balanceRows && !job.sparse) {
    throw Error(ErrorCode::InvalidArgument, "balanced strips need sparse pieces (dense pieces cost their rows)");
  }
}

std::unique_ptr<CompositingSchedule> makeRadixKSchedule(const std::vector<uint32_t>& k) {
  return detail::makeRadixKSchedule(k);
}

std::unique_ptr<CompositingSchedule> makeSchedule(const std::string& name) {
  const Entry* e = find(name);
  if (!e)
    throw Error(ErrorCode::InvalidArgument, "unknown schedule '" + name + "' (known: " +
                                                namesWith([](const ScheduleCapabilities&) { return true; }) + ")");
  return e->make();
}

}  // namespace sb
