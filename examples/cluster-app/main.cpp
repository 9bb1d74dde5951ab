// cluster-app: a minimal distributed host app. Every rank builds the bundled molecule;
// rank 0 reads one JSON camera per line on stdin, {"azimuth": 30, "elevation": 20,
// "distance": 1, "width": 640, "height": 480, "out": "f0.png"}, renders it on the
// cluster and prints the frame's stats as one JSON line; the render ranks serve until
// stdin ends.
//   mpirun -np 5 cluster-app 2x2 [TRIANGLES] < cameras.jsonl
#include <cstdio>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>
#include <sortboth/cluster_renderer.hpp>
#include <sortboth/mpi_transport.hpp>
#include <sortboth/sortboth.hpp>
#include <string>

namespace {

// One request line; throws on anything malformed, which skips the line.
sb::ClusterFrame renderLine(sb::ClusterRenderer& cluster, const sb::Scene& scene, const std::string& line,
                            std::string& out) {
  const nlohmann::json j = nlohmann::json::parse(line);
  const sb::FrameRequest request{.width = j.value("width", 640u), .height = j.value("height", 480u)};
  const sb::OrbitView view{j.value("azimuth", 30.0f), j.value("elevation", 20.0f), j.value("distance", 1.0f)};
  out = j.value("out", std::string());
  const float aspect = float(request.width) / float(std::max(request.height, 1u));
  return cluster.renderFrame(sb::Camera::orbit(scene.bounds, view, aspect), request);
}

}  // namespace

int main(int argc, char** argv) {
  sb::MpiSession mpi(argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: mpirun -np N+1 cluster-app LAYOUT [TRIANGLES] < cameras.jsonl\n");
    return 2;
  }
  std::unique_ptr<sb::Transport> world = mpi.world();
  try {
    // Every rank builds the scene; all go on only if all succeeded (the constructor below
    // is collective and would wait for a rank that gave up).
    std::optional<sb::Scene> scene;
    std::string problem;
    try {
      scene = sb::makeBuiltinScene("1hpv", {.triangles = argc > 2 ? std::stoull(argv[2]) : 200000});
    } catch (const std::exception& e) {
      problem = e.what();
    }
    if (!mpi.allSucceeded(problem.empty()))
      throw sb::Error(sb::ErrorCode::InvalidArgument, problem.empty() ? "another rank failed" : problem);
    sb::ClusterRenderer cluster(*world, *scene, {.layout = sb::ClusterLayout::parse(argv[1])});
    if (!cluster.isClient()) {
      cluster.serve();  // waits without spinning between frames
      return 0;
    }
    int failures = 0;
    for (std::string line; std::getline(std::cin, line);) {
      if (line.empty()) continue;
      std::string out;
      try {
        sb::ClusterFrame frame = renderLine(cluster, *scene, line, out);
        if (!out.empty()) sb::writeImage(out, frame.image);
        std::printf("%s\n", sb::frameStatsJson(frame.stats).c_str());
        std::fflush(stdout);
      } catch (const sb::Error& e) {
        if (e.code() != sb::ErrorCode::InvalidArgument && e.code() != sb::ErrorCode::Io) throw;  // the cluster is gone
        std::fprintf(stderr, "cluster-app: skipped a request: %s\n", e.what());
        ++failures;
      } catch (const nlohmann::json::exception& e) {
        std::fprintf(stderr, "cluster-app: skipped a line that is not a camera: %s\n", e.what());
        ++failures;
      }
    }
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cluster-app (rank %d): %s\n", world->rank(), e.what());
    // Failures inside frames reach every rank, but one before them (a bad layout on one
    // rank only, say) may not: end the job rather than leave peers waiting.
    const auto* error = dynamic_cast<const sb::Error*>(&e);
    if (!error || error->code() != sb::ErrorCode::InvalidArgument) mpi.abort(1);
    return 1;
  }
}
