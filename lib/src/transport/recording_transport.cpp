// Recording a real rank's work and messages for replay (sortboth/message_trace.hpp).
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"
#include "sortboth/error.hpp"
#include "sortboth/message_trace.hpp"
#include "transport/rank_trace.hpp"

namespace sb {
namespace {

double wallMs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// CPU time of the whole process: a renderer's queue thread (lavapipe's) works for the
// rank too. One rank per process, as under MPI.
double processCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

const char* kindName(TraceOp::Kind kind) {
  switch (kind) {
    case TraceOp::Kind::Compute:
      return "compute";
    case TraceOp::Kind::Send:
      return "send";
    case TraceOp::Kind::Receive:
      return "receive";
    case TraceOp::Kind::Mark:
      return "mark";
  }
  return "?";
}

}  // namespace

struct RecordingTransport::State {
  RankTrace trace;
  double lastCpuMs = processCpuMs();
  uint32_t frame = 0;             // the newest frame started (pipelined frames are collected after newer ones start)
  bool awaitingCommand = false;   // a render rank between frames: the next message from rank 0 starts one
  std::optional<size_t> command;  // that message's mark, labelled once its frame is known
  std::map<std::string, uint64_t> sent, received;  // messages so far per (group, from, to, tag)

  void flush() {
    const double now = processCpuMs();
    trace.ops.push_back({.kind = TraceOp::Kind::Compute, .cpuMs = std::max(0.0, now - lastCpuMs), .wallMs = wallMs()});
    lastCpuMs = now;
  }
  void resume() { lastCpuMs = processCpuMs(); }
  void mark(const std::string& what) {
    trace.ops.push_back({.kind = TraceOp::Kind::Mark, .wallMs = wallMs(), .label = what + "#" + std::to_string(frame)});
  }
  void receivedFrom(int peer, const std::string& key, uint64_t bytes) {
    trace.ops.push_back({.kind = TraceOp::Kind::Receive, .wallMs = wallMs(), .peer = peer, .bytes = bytes, .key = key});
    if (peer != 0 || trace.rank == 0) return;
    if (awaitingCommand && !command) {
      command = trace.ops.size();
      mark("from-client");  // relabelled when the frame id arrives
    } else if (frame != 0 && !awaitingCommand) {
      mark("from-client");
    }
  }
};

RecordingTransport::RecordingTransport(std::unique_ptr<Transport> inner)
    : RecordingTransport(std::move(inner), std::make_shared<State>(), "world") {
  state_->trace.rank = inner_->worldRank(inner_->rank());
}

RecordingTransport::RecordingTransport(Transport& inner)
    : inner_(&inner), state_(std::make_shared<State>()), group_("world") {
  state_->trace.rank = inner_->worldRank(inner_->rank());
}

RecordingTransport::RecordingTransport(std::unique_ptr<Transport> inner, std::shared_ptr<State> state,
                                       std::string group)
    : owned_(std::move(inner)), inner_(owned_.get()), state_(std::move(state)), group_(std::move(group)) {}

RecordingTransport::~RecordingTransport() = default;

const RankTrace& RecordingTransport::trace() {
  state_->flush();
  state_->resume();
  return state_->trace;
}

int RecordingTransport::rank() const { return inner_->rank(); }
int RecordingTransport::size() const { return inner_->size(); }
int RecordingTransport::worldRank(int r) const { return inner_->worldRank(r); }
LinkCounters& RecordingTransport::counters() { return inner_->counters(); }
void RecordingTransport::setReceiveTimeout(double seconds) { inner_->setReceiveTimeout(seconds); }
void RecordingTransport::announceFailure(const std::string& what) { inner_->announceFailure(what); }

std::string RecordingTransport::key(int fromWorld, int toWorld, int tag, bool sending) {
  const std::string kind =
      group_ + "|" + std::to_string(fromWorld) + ">" + std::to_string(toWorld) + "|" + std::to_string(tag);
  const uint64_t n = (sending ? state_->sent : state_->received)[kind]++;
  return kind + "|" + std::to_string(n);
}

void RecordingTransport::recordSend(int to, int tag, uint64_t bytes) {
  state_->flush();
  const int me = state_->trace.rank, peer = inner_->worldRank(to);
  state_->trace.ops.push_back(
      {.kind = TraceOp::Kind::Send, .wallMs = wallMs(), .peer = peer, .bytes = bytes, .key = key(me, peer, tag, true)});
}

void RecordingTransport::send(int to, int tag, std::span<const uint8_t> bytes) {
  recordSend(to, tag, bytes.size());
  inner_->send(to, tag, bytes);
  state_->resume();
}

void RecordingTransport::sendOwned(int to, int tag, std::vector<uint8_t> bytes) {
  recordSend(to, tag, bytes.size());
  inner_->sendOwned(to, tag, std::move(bytes));
  state_->resume();
}

void RecordingTransport::recv(int from, int tag, std::span<uint8_t> into) {
  state_->flush();
  const std::string k = key(inner_->worldRank(from), state_->trace.rank, tag, false);
  inner_->recv(from, tag, into);
  state_->receivedFrom(inner_->worldRank(from), k, into.size());
  state_->resume();
}

std::vector<uint8_t> RecordingTransport::recvMessage(int from, int tag) {
  state_->flush();
  const std::string k = key(inner_->worldRank(from), state_->trace.rank, tag, false);
  std::vector<uint8_t> message = inner_->recvMessage(from, tag);
  state_->receivedFrom(inner_->worldRank(from), k, message.size());
  state_->resume();
  return message;
}

std::unique_ptr<PendingReceive> RecordingTransport::irecv(int from, int tag, std::span<uint8_t> into) {
  // Matched in the order posted; recorded when waited for, which is when the rank needs it.
  struct Pending final : PendingReceive {
    std::shared_ptr<State> state;
    std::unique_ptr<PendingReceive> inner;
    int peer = 0;
    std::string key;
    uint64_t bytes = 0;
    void wait() override {
      state->flush();
      inner->wait();
      state->receivedFrom(peer, key, bytes);
      state->resume();
    }
  };
  state_->flush();
  auto pending = std::make_unique<Pending>();
  pending->state = state_;
  pending->peer = inner_->worldRank(from);
  pending->bytes = into.size();
  pending->key = key(pending->peer, state_->trace.rank, tag, false);
  pending->inner = inner_->irecv(from, tag, into);
  state_->resume();
  return pending;
}

int RecordingTransport::waitForFirst(std::span<const int> from, int tag) {
  state_->flush();  // waiting is not compute; the receive that follows is recorded
  const int first = inner_->waitForFirst(from, tag);
  state_->resume();
  return first;
}

std::unique_ptr<Transport> RecordingTransport::subgroup(const std::vector<int>& members) {
  std::string group;
  for (int m : members) {
    if (!group.empty()) group += ',';
    group += std::to_string(inner_->worldRank(m));
  }
  std::unique_ptr<Transport> inner = inner_->subgroup(members);
  if (!inner) return nullptr;
  return std::unique_ptr<Transport>(new RecordingTransport(std::move(inner), state_, group));
}

void RecordingTransport::note(const char* what) {
  inner_->note(what);
  state_->flush();
  state_->mark(what);
  state_->resume();
}

void RecordingTransport::setFrameId(uint32_t frame) {
  inner_->setFrameId(frame);
  State& st = *state_;
  if (frame == 0) {  // a render rank waiting for the next frame command
    st.awaitingCommand = true;
    return;
  }
  if (st.command) st.trace.ops[*st.command].label = "from-client#" + std::to_string(frame);
  st.command.reset();
  st.awaitingCommand = false;
  if (frame <= st.frame) return;  // an older frame, collected (pipelined) or answered again
  st.flush();
  st.frame = frame;
  st.mark("frame");
  st.resume();
}

void writeRankTrace(const RankTrace& trace, const std::filesystem::path& path) {
  detail::AtomicFile file(path);
  {
    std::ofstream out(file.temporaryPath());
    out << nlohmann::json{{"rank", trace.rank}}.dump() << "\n";
    for (const TraceOp& op : trace.ops) {
      nlohmann::json line{{"op", kindName(op.kind)}, {"wall_ms", op.wallMs}};
      if (op.kind == TraceOp::Kind::Compute) line["cpu_ms"] = op.cpuMs;
      if (op.kind == TraceOp::Kind::Send || op.kind == TraceOp::Kind::Receive)
        line.update({{"peer", op.peer}, {"bytes", op.bytes}, {"key", op.key}});
      if (op.kind == TraceOp::Kind::Mark) line["label"] = op.label;
      out << line.dump() << "\n";
    }
    if (!out) throw Error(ErrorCode::Io, "cannot write the message trace " + path.string());
  }
  file.commit();
}

RankTrace readRankTrace(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw LoadError(path.string(), "cannot open the message trace");
  RankTrace trace;
  std::string text;
  size_t line = 0;
  const auto bad = [&](const std::string& problem) {
    throw LoadError(path.string(), "line " + std::to_string(line) + ": " + problem);
  };
  // nlohmann casts numbers silently: ranges are checked here.
  const auto whole = [&](const nlohmann::json& j, const char* key, uint64_t most) {
    const nlohmann::json& v = j.at(key);
    if (!v.is_number_unsigned() || v.get<uint64_t>() > most)
      bad(std::string(key) + " must be a whole number up to " + std::to_string(most));
    return v.get<uint64_t>();
  };
  const auto real = [&](const nlohmann::json& j, const char* key) {
    const nlohmann::json& v = j.at(key);
    if (!v.is_number() || !(v.get<double>() >= 0) || !std::isfinite(v.get<double>()))
      bad(std::string(key) + " must be a finite number >= 0");
    return v.get<double>();
  };
  try {
    while (std::getline(in, text)) {
      ++line;
      const nlohmann::json j = nlohmann::json::parse(text);
      if (line == 1) {
        trace.rank = int(whole(j, "rank", 1u << 20));
        continue;
      }
      TraceOp op;
      const std::string kind = j.at("op").get<std::string>();
      op.wallMs = real(j, "wall_ms");
      if (kind == "compute") {
        op.kind = TraceOp::Kind::Compute;
        op.cpuMs = real(j, "cpu_ms");
      } else if (kind == "send" || kind == "receive") {
        op.kind = kind == "send" ? TraceOp::Kind::Send : TraceOp::Kind::Receive;
        op.peer = int(whole(j, "peer", 1u << 20));
        op.bytes = whole(j, "bytes", uint64_t{1} << 48);
        op.key = j.at("key").get<std::string>();
      } else if (kind == "mark") {
        op.kind = TraceOp::Kind::Mark;
        op.label = j.at("label").get<std::string>();
      } else {
        bad("unknown step '" + kind + "'");
      }
      trace.ops.push_back(std::move(op));
    }
  } catch (const nlohmann::json::exception& e) {
    bad(std::string("not a trace step: ") + e.what());
  }
  if (line == 0) throw LoadError(path.string(), "an empty message trace");
  return trace;
}

}  // namespace sb
