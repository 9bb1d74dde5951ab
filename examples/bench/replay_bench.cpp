// sortboth-bench replay: a run recorded with `sortboth-viewer --trace-messages` replayed
// on the virtual cluster's network model, frame by frame against its own wall clock.
#include <fmt/core.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "bench/virtual_runs.hpp"
#include "sortboth/error.hpp"
#include "sortboth/message_trace.hpp"

namespace sb::bench {
namespace {

struct ReplayOptions {
  std::string prefix, layout, network = "2004", json;
  double intraGbps = 0, intraLatencyUs = -1, interGbps = 0, interLatencyUs = -1;
  uint32_t skip = 1;
  uint64_t rendezvousBytes = 0;
};

int runReplay(const ReplayOptions& o) {
  const ClusterLayout layout = ClusterLayout::parse(o.layout);
  NetworkModel network =
      withOverrides(NetworkModel::preset(o.network), o.intraGbps, o.intraLatencyUs, o.interGbps, o.interLatencyUs);
  network.intra.rendezvousBytes = network.inter.rendezvousBytes = o.rendezvousBytes;
  const TraceReplay replay = replayRecordedRun(o.prefix, network, layout);
  if (replay.frames.size() <= o.skip)
    throw Error(ErrorCode::InvalidArgument, "replay: the trace has no frames after --skip");
  fmt::print(
      "{:>6} {:>12} {:>12} {:>7} {:>12} {:>12} {:>7}   (modelled: MODELLED on intra {:.3g} Gbit/s {:.3g} ms, inter "
      "{:.3g} Gbit/s {:.3g} "
      "ms)\n",
      "frame", "measured ms", "modelled ms", "err", "server meas.", "server mod.", "err",
      network.intra.bitsPerSecond / 1e9, network.intra.latencyMs, network.inter.bitsPerSecond / 1e9,
      network.inter.latencyMs);
  std::vector<double> measured, modelled, serverMeasured, serverModelled;
  for (size_t i = o.skip; i < replay.frames.size(); ++i) {
    const TraceReplay::Frame& f = replay.frames[i];
    auto err = [](double model, double real) { return real > 0 ? 100.0 * (model - real) / real : 0.0; };
    fmt::print("{:>6} {:>12.1f} {:>12.1f} {:>6.0f}% {:>12.1f} {:>12.1f} {:>6.0f}%\n", f.frame, f.measuredMs,
               f.modelledMs, err(f.modelledMs, f.measuredMs), f.measuredServerMs, f.modelledServerMs,
               err(f.modelledServerMs, f.measuredServerMs));
    measured.push_back(f.measuredMs);
    modelled.push_back(f.modelledMs);
    serverMeasured.push_back(f.measuredServerMs);
    serverModelled.push_back(f.modelledServerMs);
  }
  const double frames = double(replay.runFrames);  // the bytes are the whole run's
  const nlohmann::json summary{{"layout", layout.text()},
                               {"frames", replay.frames.size() - o.skip},
                               {"frame_ms_measured", median(measured)},
                               {"frame_ms_modelled", median(modelled)},
                               {"server_ms_measured", median(serverMeasured)},
                               {"server_ms_modelled", median(serverModelled)},
                               {"bytes_intra_per_frame", double(replay.bytes[0]) / frames},
                               {"bytes_inter_per_frame", double(replay.bytes[1]) / frames},
                               {"cpu_ms_per_rank", replay.cpuMs}};
  fmt::print("{}\n", summary.dump());
  if (!o.json.empty()) std::ofstream(o.json, std::ios::app) << summary.dump() << "\n";
  return 0;
}

}  // namespace

void addReplayBench(CLI::App& app, int& exitCode) {
  auto options = std::make_shared<ReplayOptions>();
  CLI::App* c = app.add_subcommand("replay",
                                   "A run recorded with sortboth-viewer --trace-messages, replayed on the network "
                                   "model (MODELLED) against its wall clock");
  c->add_option("prefix", options->prefix, "The viewer's --trace-messages PREFIX (reads PREFIX.<rank>.jsonl)")
      ->required();
  c->add_option("--layout", options->layout, "The run's layout (KxN or a,b,c)")->required();
  c->add_option("--network", options->network, "Network preset the custom values below override (2004, modern)")
      ->capture_default_str();
  c->add_option("--intra-gbps", options->intraGbps, "Intra-cluster bandwidth (Gbit/s)");
  c->add_option("--intra-latency-us", options->intraLatencyUs, "Intra-cluster latency (us)");
  c->add_option("--inter-gbps", options->interGbps, "Bandwidth between clusters and to the display (Gbit/s)");
  c->add_option("--inter-latency-us", options->interLatencyUs, "Latency between clusters and to the display (us)");
  c->add_option("--rendezvous-bytes", options->rendezvousBytes,
                "Messages above this pay two more latencies (MPI's rendezvous; OpenMPI over TCP: 65536); 0 = off")
      ->capture_default_str();
  c->add_option("--skip", options->skip, "Leading frames left out of the medians (start-up)")->capture_default_str();
  c->add_option("--json", options->json, "Append the summary as one JSON line to FILE");
  c->callback([options, &exitCode] { exitCode = runReplay(*options); });
}

}  // namespace sb::bench
