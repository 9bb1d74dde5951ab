// Under mpirun: one rank's transport fails on its 4th send, in the middle of a frame of a
// ClusterRenderer. Every rank must leave with an sb::Error (printed as one line "rank R:
// sb::Error(CODE): WHAT") instead of hanging; exit 0 when this rank got one.
#include <cstdio>
#include <string>

#include "sortboth/cluster_renderer.hpp"
#include "sortboth/mpi_transport.hpp"
#include "sortboth/sortboth.hpp"
#include "support/failing_transport.hpp"

int main(int argc, char** argv) {
  sb::MpiSession mpi(argc, argv);
  const int failingRank = argc > 1 ? std::stoi(argv[1]) : 1;
  std::unique_ptr<sb::Transport> world = mpi.world();
  const int rank = world->rank();
  auto sendsLeft = std::make_shared<std::atomic<int>>(rank == failingRank ? 4 : 1 << 30);
  sb::test::FailingTransport faulty(*world, sendsLeft);
  try {
    const sb::Scene scene = sb::makeBuiltinScene("molecule", {.triangles = 8000});
    sb::ClusterRenderer cluster(faulty, scene, {.layout = sb::ClusterLayout::parse("2x2")});
    if (!cluster.isClient()) {
      cluster.serve();
    } else {
      const sb::Camera camera = sb::Camera::orbit(scene.bounds, {}, 4.0f / 3.0f);
      for (int f = 0; f < 4; ++f) cluster.renderFrame(camera, {.width = 64, .height = 48});
    }
  } catch (const sb::Error& e) {
    std::printf("rank %d: sb::Error(%s): %s\n", rank, sb::errorCodeName(e.code()), e.what());
    return 0;
  }
  std::printf("rank %d: no error\n", rank);
  return 1;
}
