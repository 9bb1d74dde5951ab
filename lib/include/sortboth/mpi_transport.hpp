#pragma once
// The MPI implementation of sb::Transport (separate library target sortboth::mpi, so the
// core never includes mpi.h). Every message carries a validated header: magic, version,
// kind (the tag), frame id and payload size; anything else is an error, not UB.
#include <memory>

#include "sortboth/transport.hpp"

namespace sb {

/// Owns MPI initialisation; MPI_Finalize runs when it is destroyed.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// The transport over MPI_COMM_WORLD.
  std::unique_ptr<Transport> world();
  /// Ends every rank (MPI_Abort, half a second after the call so that peers can report
  /// the failure notice they got): for errors that leave peers waiting.
  [[noreturn]] void abort(int code);
  /// An MPI_Allreduce of `ok` over the world: true only when every rank passes true.
  bool allSucceeded(bool ok);

  /// Send buffers that MPI may still read when a transport ends after a failure: freed
  /// only once MPI_Finalize has returned.
  struct Unfinished;

 private:
  std::shared_ptr<Unfinished> unfinished_;
};

/// Sets the frame id that outgoing headers carry and incoming ones must match (0 = any).
void setMpiFrameId(Transport& transport, uint32_t frame);

}  // namespace sb
