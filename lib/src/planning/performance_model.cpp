// The analytical model (eqs. 6.3.4 / 6.3.5 plus calibrated lavapipe terms) and its fit.
#include "sortboth/performance_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"
#include "support/statistics.hpp"

namespace sb {
namespace {

using detail::median;

// Solves A x = y (normal equations) by Gaussian elimination with partial pivoting, on
// columns scaled to a unit diagonal; false when any pivot is tiny against its diagonal
// (the columns are nearly dependent and the solution would be noise).
bool solve3(double A[3][3], double y[3], double x[3]) {
  double scale[3];
  for (int c = 0; c < 3; ++c) {
    if (!(A[c][c] > 0)) return false;
    scale[c] = 1.0 / std::sqrt(A[c][c]);
  }
  double M[3][3], b[3];
  for (int r = 0; r < 3; ++r) {
    b[r] = y[r] * scale[r];
    for (int c = 0; c < 3; ++c) M[r][c] = A[r][c] * scale[r] * scale[c];
  }
  for (int c = 0; c < 3; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 3; ++r)
      if (std::abs(M[r][c]) > std::abs(M[pivot][c])) pivot = r;
    if (std::abs(M[pivot][c]) < 1e-9) return false;  // the scaled diagonal is 1
    std::swap(M[c], M[pivot]);
    std::swap(b[c], b[pivot]);
    for (int r = c + 1; r < 3; ++r) {
      const double f = M[r][c] / M[c][c];
      for (int k = c; k < 3; ++k) M[r][k] -= f * M[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = 2; r >= 0; --r) {
    double v = b[r];
    for (int k = r + 1; k < 3; ++k) v -= M[r][k] * x[k];
    x[r] = v / M[r][r];
  }
  for (int c = 0; c < 3; ++c) x[c] *= scale[c];
  return true;
}

}  // namespace

double PerformanceModel::serverMs(PipelineMode mode, uint32_t clusters, uint32_t nodes, uint32_t width, uint32_t height,
                                  uint64_t triangles, const NetworkModel& network) const {
  return serverMs(mode, clusters, nodes, width, height, triangles, network, 0.0);
}

double PerformanceModel::serverMs(PipelineMode mode, uint32_t clusters, uint32_t nodes, uint32_t width, uint32_t height,
                                  uint64_t triangles, const NetworkModel& network, double renderImbalanceGiven) const {
  if (clusters == 0 || nodes == 0 || nodes % clusters != 0) {
    throw Error(ErrorCode::InvalidArgument, "performance model: K must divide N");
  }
  const double P = double(width) * height, K = clusters, N = nodes, n = N / K;
  // Screen boxes grow with the resolution: w was measured at the calibration size.
  const double w = boxEdgePixels * std::sqrt(P / (double(calibrationWidth) * calibrationHeight));
  const bool depth = usesDepthCompositing(mode);
  const double slabs = depth ? 1.0 : 1.0 + slabOverlap * (n - 1);  // ILCA slabs overlap in depth as well
  const double overlap = std::pow(1.0 + w * std::sqrt(K / P), 2.0) * slabs;
  const double extra = msPerExtraTriangle > 0 ? msPerExtraTriangle : msPerTriangle;
  const double drawnMs = double(triangles) / N * (msPerTriangle + (overlap - 1.0) * extra);
  const double imbalance = renderImbalanceGiven > 0 ? renderImbalanceGiven : n == 1 ? renderImbalance : slabImbalance;
  const double render = imbalance * (fixedMs + drawnMs + msPerTilePixel * P / K);
  if (n == 1) return render;
  const double bitsPerPixel = depth ? 64.0 : 32.0;
  const double composite = P / (K * pixelsPerMs);
  // Each node sends (n - 1) / n of its tile-sized layer, one piece per peer, on its own link.
  return render + composite + evenExchangeMs(P / K, n, bitsPerPixel, network) + (n - 1) * perPeerMs;
}

double PerformanceModel::evenExchangeMs(double tilePixels, double n, double bitsPerPixel,
                                        const NetworkModel& network) const {
  return byteFraction * tilePixels * bitsPerPixel / network.intra.bitsPerSecond * 1e3 * (n - 1) / n +
         (n - 1) * network.intra.latencyMs;
}

namespace {

// What the calibration frames say, term by term.
struct CalibrationData {
  std::vector<CostSample> renders;
  std::vector<double> rates, depthRates, boxes, drawnEdges, imbalances, slabImbalances, fractions;
  struct SlabRun {
    double clusters, nodesPerCluster, drawnOverFrame;
  };
  std::vector<SlabRun> slabRuns;
  // Per frame: summed render ms against (triangles on screen, drawn beyond them, tile pixels of all nodes).
  struct FrameWork {
    double onScreen, extra, pixels, ms;
  };
  std::vector<FrameWork> work;

  void add(const ModelSample& s, uint32_t width, uint32_t height);
};

void CalibrationData::add(const ModelSample& s, uint32_t width, uint32_t height) {
  const VirtualFrame& f = s.frame;
  double sum = 0, slowest = 0;
  for (double ms : f.nodeRenderMs) {
    sum += ms;
    slowest = std::max(slowest, ms);
  }
  if (sum > 0)
    (f.layout.nodes() == f.layout.clusters() ? imbalances : slabImbalances)
        .push_back(slowest * double(f.nodeRenderMs.size()) / sum);
  // Dense bytes inside clusters: every node sends (n - 1) / n of its tile-sized layer.
  double dense = 0;
  for (uint32_t k = 0; k < f.layout.clusters(); ++k) {
    const double n = f.layout.sizes[k];
    dense += (n - 1) * f.tilePixels * (usesDepthCompositing(s.mode) ? 8 : 4);
  }
  if (dense > 0) fractions.push_back(double(f.bytesInsideClusters) / dense);
  for (size_t j = 0; j < f.nodeRenderMs.size(); ++j) {
    renders.push_back({double(f.nodeTriangles[j]), f.tilePixels, f.nodeRenderMs[j]});
    if (j < f.nodeCompositeMs.size() && f.nodeCompositeMs[j] > 0) {
      (usesDepthCompositing(s.mode) ? depthRates : rates).push_back(f.tilePixels / f.nodeCompositeMs[j]);
    }
  }
  // w from the overlap the nodes really drew (after culling), solving the overlap term
  // for the sort-first runs; the group boxes' size where there is none.
  const uint32_t clusters = f.layout.clusters();
  const double drawn = std::accumulate(f.nodeTriangles.begin(), f.nodeTriangles.end(), 0.0);
  if (clusters > 1 && f.layout.nodes() == clusters && f.partition.trianglesInFrame > 0 && drawn > 0) {
    const double e = 2.0;  // tiles only: in sort-both runs the slabs' own overlap would be read as w
    const double overlap = std::max(1.0, drawn / double(f.partition.trianglesInFrame));
    drawnEdges.push_back((std::pow(overlap, 1.0 / e) - 1.0) / std::sqrt(double(clusters) / (double(width) * height)));
  }
  if (!usesDepthCompositing(s.mode) && f.layout.nodes() > clusters && f.partition.trianglesInFrame > 0 && drawn > 0) {
    slabRuns.push_back(
        {double(clusters), double(f.layout.nodes()) / clusters, drawn / double(f.partition.trianglesInFrame)});
  }
  if (f.partition.meanBoxWidth > 0) boxes.push_back(std::sqrt(f.partition.meanBoxWidth * f.partition.meanBoxHeight));
  if (f.partition.trianglesInFrame > 0 && sum > 0) {
    const double onScreen = double(f.partition.trianglesInFrame);
    work.push_back({onScreen, std::max(0.0, drawn - onScreen), f.tilePixels * double(f.nodeRenderMs.size()), sum});
  }
}

// ms = t0 + a triangles + b pixels over every node's render; a negative intercept is
// noise, not a saving: refit through the origin (2x2 normal equations) instead of
// clamping, which would bias both slopes.
CostCalibration fitRenderCost(const std::vector<CostSample>& renders) {
  CostCalibration fit = fitCostModel(renders);
  if (fit.fixedMs >= 0) return fit;
  double tt = 0, tp = 0, pp = 0, tm = 0, pm = 0;
  for (const CostSample& r : renders) {
    tt += r.triangles * r.triangles;
    tp += r.triangles * r.pixels;
    pp += r.pixels * r.pixels;
    tm += r.triangles * r.ms;
    pm += r.pixels * r.ms;
  }
  const double det = tt * pp - tp * tp;
  if (det > 0) {
    fit.msPerTriangle = (tm * pp - pm * tp) / det;
    fit.msPerPixel = (pm * tt - tm * tp) / det;
    fit.fixedMs = 0;
  }
  return fit;
}

// The frames' work, where the layouts differ in how much they draw beyond the frame's
// triangles: ms = a onScreen + b extra + kP pixels (3x3 normal equations; t0 folds into a).
// Each frame's equation is divided by its time (relative errors), so sort-last's frames,
// several times sort-first's summed work, do not decide the fit alone.
void fitDrawnWork(const std::vector<CalibrationData::FrameWork>& work, PerformanceModel& model) {
  if (work.size() < 3) return;
  double A[3][3] = {}, y[3] = {};
  for (const CalibrationData::FrameWork& fw : work) {
    const double weight = 1.0 / fw.ms;
    const double x[3] = {fw.onScreen * weight, fw.extra * weight, fw.pixels * weight};
    const double ms = fw.ms * weight;
    for (int r = 0; r < 3; ++r) {
      y[r] += x[r] * ms;
      for (int c = 0; c < 3; ++c) A[r][c] += x[r] * x[c];
    }
  }
  double solution[3];
  if (solve3(A, y, solution) && solution[0] > 0 && solution[1] > 0 && solution[2] >= 0) {
    model.msPerTriangle = solution[0];
    model.msPerExtraTriangle = solution[1];
    model.msPerTilePixel = solution[2];
    model.fixedMs = 0;  // folded into msPerTriangle: every calibration frame has the same N
  }
}

// tau: what the compositing frames spent after their slowest render beyond compositing
// and the even exchange, per peer.
double fitPerPeerMs(const std::vector<ModelSample>& samples, const PerformanceModel& model) {
  std::vector<double> exchanges;
  for (const ModelSample& s : samples) {
    const VirtualFrame& f = s.frame;
    const double n = double(f.layout.nodes()) / f.layout.clusters();
    if (n < 2 || f.layout.sizes.empty()) continue;
    const double even = model.evenExchangeMs(f.tilePixels, n, usesDepthCompositing(s.mode) ? 64.0 : 32.0, f.network);
    const double spent = f.serverMs - f.renderMsMax - f.tilePixels / model.pixelsPerMs;
    exchanges.push_back(std::max(0.0, spent - even) / (n - 1));
  }
  return exchanges.empty() ? 0.0 : median(exchanges);
}

}  // namespace

PerformanceModel fitPerformanceModel(const std::vector<ModelSample>& samples, uint32_t width, uint32_t height) {
  CalibrationData data;
  for (const ModelSample& s : samples) data.add(s, width, height);
  if (data.rates.empty()) data.rates = data.depthRates;  // a memory budget left only the depth modes to calibrate on
  if (data.renders.size() < 3 || data.rates.empty()) {
    throw Error(ErrorCode::InvalidArgument, "performance model: calibration needs frames with and without compositing");
  }
  const CostCalibration fit = fitRenderCost(data.renders);
  PerformanceModel model;
  model.msPerTriangle = std::max(fit.msPerTriangle, 1e-9);
  model.msPerTilePixel = std::max(fit.msPerPixel, 0.0);
  model.fixedMs = std::max(fit.fixedMs, 0.0);
  fitDrawnWork(data.work, model);
  model.pixelsPerMs = median(data.rates);
  model.boxEdgePixels = !data.drawnEdges.empty() ? median(data.drawnEdges)
                        : data.boxes.empty()     ? 0
                                                 : median(data.boxes);
  // z: what the slab runs drew beyond the tiles' overlap, per extra slab.
  std::vector<double> slabOverlaps;
  for (const CalibrationData::SlabRun& r : data.slabRuns) {
    const double tiles = std::pow(1.0 + model.boxEdgePixels * std::sqrt(r.clusters / (double(width) * height)), 2.0);
    slabOverlaps.push_back(std::max(0.0, (r.drawnOverFrame / tiles - 1.0) / (r.nodesPerCluster - 1.0)));
  }
  model.slabOverlap = median(slabOverlaps);
  model.slabImbalance = data.slabImbalances.empty() ? (data.imbalances.empty() ? 1.0 : median(data.imbalances))
                                                    : median(data.slabImbalances);
  model.renderImbalance = data.imbalances.empty() ? model.slabImbalance : median(data.imbalances);
  model.byteFraction = data.fractions.empty() ? 1.0 : median(data.fractions);
  model.perPeerMs = fitPerPeerMs(samples, model);
  model.calibrationWidth = width;
  model.calibrationHeight = height;
  model.device = fit.device;
  return model;
}

void savePerformanceModel(const std::string& path, const PerformanceModel& m) {
  const nlohmann::json j{{"ms_per_triangle", m.msPerTriangle},
                         {"ms_per_tile_pixel", m.msPerTilePixel},
                         {"fixed_ms", m.fixedMs},
                         {"composite_pixels_per_ms", m.pixelsPerMs},
                         {"box_edge_pixels", m.boxEdgePixels},
                         {"slab_overlap", m.slabOverlap},
                         {"render_imbalance", m.renderImbalance},
                         {"slab_imbalance", m.slabImbalance},
                         {"byte_fraction", m.byteFraction},
                         {"ms_per_extra_triangle", m.msPerExtraTriangle},
                         {"per_peer_ms", m.perPeerMs},
                         {"calibration_size", {m.calibrationWidth, m.calibrationHeight}},
                         {"device", m.device}};
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw Error(ErrorCode::Io, "cannot write " + path);
}

namespace {

#include "builtin_model.inc"  // kBuiltinModelJson: results/model_modern.json (lib/CMakeLists.txt)

// The model in JSON text; `where` names it in messages.
PerformanceModel parseModel(std::istream& in, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    PerformanceModel m;
    m.msPerTriangle = j.at("ms_per_triangle");
    m.msPerTilePixel = j.at("ms_per_tile_pixel");
    m.fixedMs = j.at("fixed_ms");
    m.pixelsPerMs = j.at("composite_pixels_per_ms");
    m.boxEdgePixels = j.at("box_edge_pixels");
    m.slabOverlap = j.value("slab_overlap", 0.0);
    m.renderImbalance = j.value("render_imbalance", 1.0);
    m.slabImbalance = j.value("slab_imbalance", m.renderImbalance);
    m.byteFraction = j.value("byte_fraction", 1.0);
    m.msPerExtraTriangle = j.value("ms_per_extra_triangle", 0.0);
    m.perPeerMs = j.value("per_peer_ms", 0.0);
    m.calibrationWidth = j.at("calibration_size").at(0);
    m.calibrationHeight = j.at("calibration_size").at(1);
    m.device = j.value("device", "");
    if (!(m.msPerTriangle > 0) || !(m.pixelsPerMs > 0))
      throw Error(ErrorCode::Load, where + ": rates must be positive");
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw LoadError(where, std::string("not a performance model: ") + e.what());
  }
}

}  // namespace

PerformanceModel loadPerformanceModel(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::Io, "cannot read the performance model " + path);
  return parseModel(in, path);
}

PerformanceModel defaultLavapipeModel() {
  // The modern-network fit of the last scripts/make-results run, as committed; sigma goes
  // back to 1 (dense layers), the viewer's default being dense.
  std::istringstream in(kBuiltinModelJson);
  PerformanceModel m = parseModel(in, "results/model_modern.json (built in)");
  m.byteFraction = 1.0;
  m.device = "lavapipe (built-in)";
  return m;
}

}  // namespace sb
