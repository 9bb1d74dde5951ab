// The cost model's k from measured render times (§4.1.1): a least-squares plane through
// (triangles, pixels, ms), stored as JSON so runs can reuse it.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "partition/screen_projection.hpp"
#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"

namespace sb {

std::vector<CostProbe> costProbes(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height) {
  const std::vector<ScreenInterval> intervals = projectUnits(scene, camera, width, height, {});
  std::vector<CostProbe> probes;
  for (const uint32_t divisions : {1u, 2u, 4u, 8u}) {
    for (const uint32_t stride : {1u, 2u, 4u}) {
      const uint32_t w = width / divisions, h = height / divisions;
      CostProbe probe{.tile = Rect{(width - w) / 2, (height - h) / 2, w, h}};  // centred: where the scene is
      for (size_t i = 0; i < intervals.size(); i += stride) {
        const ScreenInterval& s = intervals[i];
        const uint32_t x0 = std::max(s.x0, probe.tile.x), x1 = std::min(s.x1, probe.tile.x + w - 1);
        const uint32_t y0 = std::max(s.y0, probe.tile.y), y1 = std::min(s.y1, probe.tile.y + h - 1);
        if (x0 > x1 || y0 > y1) continue;
        probe.groups.push_back(scene.groupTree[s.unit].firstGroup);
        probe.triangles += double(scene.groupTree[s.unit].triangles);
        probe.pixels += double(x1 - x0 + 1) * double(y1 - y0 + 1);
      }
      probes.push_back(std::move(probe));
    }
  }
  return probes;
}

CostCalibration fitCostModel(const std::vector<CostSample>& samples) {
  if (samples.size() < 3) throw Error(ErrorCode::InvalidArgument, "cost calibration needs at least 3 samples");
  // Normal equations of ms = t0 + a * triangles + b * pixels, in double.
  double s[3][4] = {};
  for (const CostSample& x : samples) {
    const double row[3] = {1.0, x.triangles, x.pixels};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) s[i][j] += row[i] * row[j];
      s[i][3] += row[i] * x.ms;
    }
  }
  for (int c = 0; c < 3; ++c) {  // Gauss-Jordan with partial pivoting
    int pivot = c;
    for (int r = c + 1; r < 3; ++r)
      if (std::abs(s[r][c]) > std::abs(s[pivot][c])) pivot = r;
    for (int k = 0; k < 4; ++k) std::swap(s[c][k], s[pivot][k]);
    if (std::abs(s[c][c]) < 1e-12 * (1.0 + std::abs(s[0][0]))) {
      throw Error(ErrorCode::InvalidArgument, "cost calibration: samples do not separate triangles from pixels");
    }
    for (int r = 0; r < 3; ++r) {
      if (r == c) continue;
      const double f = s[r][c] / s[c][c];
      for (int k = 0; k < 4; ++k) s[r][k] -= f * s[c][k];
    }
  }
  CostCalibration out;
  out.fixedMs = s[0][3] / s[0][0];
  out.msPerTriangle = s[1][3] / s[1][1];
  out.msPerPixel = s[2][3] / s[2][2];
  out.k = out.msPerTriangle > 0 ? std::max(0.0, out.msPerPixel / out.msPerTriangle) : 0.0;
  return out;
}

void saveCostCalibration(const std::string& path, const CostCalibration& c) {
  std::ofstream file(path);
  if (!file) throw Error(ErrorCode::Io, "cannot write " + path);
  file << nlohmann::json{{"device", c.device},
                         {"k", c.k},
                         {"ms_per_triangle", c.msPerTriangle},
                         {"ms_per_pixel", c.msPerPixel},
                         {"fixed_ms", c.fixedMs}}
              .dump(1)
       << "\n";
}

CostCalibration loadCostCalibration(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw LoadError(path, "cannot read the cost calibration");
  try {
    const nlohmann::json j = nlohmann::json::parse(file);
    CostCalibration c;
    c.k = j.at("k").get<double>();
    c.msPerTriangle = j.value("ms_per_triangle", 0.0);
    c.msPerPixel = j.value("ms_per_pixel", 0.0);
    c.fixedMs = j.value("fixed_ms", 0.0);
    c.device = j.value("device", std::string());
    if (!std::isfinite(c.k) || c.k < 0) throw LoadError(path, "k must be a non-negative number");
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw LoadError(path, std::string("not a cost calibration: ") + e.what());
  }
}

}  // namespace sb
