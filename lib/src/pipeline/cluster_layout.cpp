// Cluster layouts ("4x8", "3,5,2") and pipeline mode names.
#include <algorithm>
#include <charconv>
#include <numeric>

#include "sortboth/error.hpp"
#include "sortboth/pipeline.hpp"

namespace sb {
namespace {

[[noreturn]] void badLayout(const std::string& text) {
  throw Error(ErrorCode::InvalidArgument,
              "invalid layout '" + text + "' (expected KxN, e.g. 4x8, or cluster sizes a,b,c)");
}

// A positive count; anything else (empty, sign, junk, zero, absurd) is a bad layout.
uint32_t parseCount(std::string_view part, const std::string& text) {
  uint32_t value = 0;
  const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
  if (part.empty() || error != std::errc() || end != part.data() + part.size() || value == 0 || value > 4096)
    badLayout(text);
  return value;
}

}  // namespace

PipelineMode parsePipelineMode(const std::string& text) {
  if (text == "sort-first") return PipelineMode::SortFirst;
  if (text == "sort-last") return PipelineMode::SortLast;
  if (text == "sort-last-depth") return PipelineMode::SortLastDepth;
  if (text == "sort-both") return PipelineMode::SortBoth;
  if (text == "sort-both-depth") return PipelineMode::SortBothDepth;
  throw Error(ErrorCode::InvalidArgument,
              "unknown mode '" + text + "' (sort-both, sort-first, sort-last, sort-last-depth, sort-both-depth)");
}

const char* pipelineModeName(PipelineMode mode) {
  switch (mode) {
    case PipelineMode::SortFirst:
      return "sort-first";
    case PipelineMode::SortLast:
      return "sort-last";
    case PipelineMode::SortLastDepth:
      return "sort-last-depth";
    case PipelineMode::SortBoth:
      return "sort-both";
    case PipelineMode::SortBothDepth:
      return "sort-both-depth";
  }
  return "?";
}

ClusterLayout ClusterLayout::parse(const std::string& text) {
  ClusterLayout layout;
  if (const auto x = text.find('x'); x != std::string::npos) {
    const uint32_t k = parseCount(std::string_view(text).substr(0, x), text);
    const uint32_t n = parseCount(std::string_view(text).substr(x + 1), text);
    if (uint64_t{k} * n > 4096) badLayout(text);
    layout.sizes.assign(k, n);
  } else {
    std::string_view rest(text);
    while (true) {
      const auto comma = rest.find(',');
      layout.sizes.push_back(parseCount(rest.substr(0, comma), text));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    if (layout.nodes() > 4096) badLayout(text);
  }
  return layout;
}

ClusterLayout ClusterLayout::forMode(PipelineMode mode) const {
  const uint32_t n = nodes();
  if (mode == PipelineMode::SortFirst) return {std::vector<uint32_t>(n, 1)};
  if (mode == PipelineMode::SortLast || mode == PipelineMode::SortLastDepth) return {{n}};
  return *this;
}

uint32_t ClusterLayout::nodes() const { return std::accumulate(sizes.begin(), sizes.end(), 0u); }

uint32_t ClusterLayout::firstNode(uint32_t k) const { return std::accumulate(sizes.begin(), sizes.begin() + k, 0u); }

uint32_t ClusterLayout::clusterOf(uint32_t node) const {
  for (uint32_t k = 0, first = 0; k < sizes.size(); first += sizes[k], ++k)
    if (node < first + sizes[k]) return k;
  throw Error(ErrorCode::InvalidArgument, "node " + std::to_string(node) + " is not in the layout");
}

std::string ClusterLayout::text() const {
  if (sizes.empty()) return "";
  if (std::all_of(sizes.begin(), sizes.end(), [&](uint32_t s) { return s == sizes[0]; }))
    return std::to_string(sizes.size()) + "x" + std::to_string(sizes[0]);
  std::string out;
  for (uint32_t s : sizes) out += (out.empty() ? "" : ",") + std::to_string(s);
  return out;
}

}  // namespace sb
