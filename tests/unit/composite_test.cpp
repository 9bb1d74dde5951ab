// Compositing schedules over the in-process transport: every schedule x mode x n x size
// gives the serial C++ reference image; the transport itself fails loudly, never hangs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstring>
#include <mutex>
#include <numeric>
#include <thread>

#include "composite/layer_rows.hpp"
#include "composite/strip_split.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/error.hpp"
#include "sortboth/transport.hpp"

namespace sb {
namespace {

enum class Content { Opaque, Translucent, Empty };

// Layer `index` of a deterministic set: premultiplied, about half the pixels covered.
Image makeLayer(uint32_t w, uint32_t h, uint32_t index, Content content, bool withDepth) {
  Image image(w, h, PixelFormat::Rgba8);
  uint64_t state = 0x9e3779b97f4a7c15ULL * (index + 1);
  auto next = [&] { return (state = state * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      uint8_t* p = image.pixel(x, y);
      const bool covered = content != Content::Empty && next() % 2 == 0;
      const auto alpha = static_cast<uint8_t>(!covered ? 0 : content == Content::Opaque ? 255 : 1 + next() % 255);
      for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(alpha ? next() % (alpha + 1) : 0);
      p[3] = alpha;
      if (withDepth) image.depth()[uint64_t{y} * w + x] = covered ? float(next() % 1000) / 1000.0f : 1.0f;
    }
  }
  return image;
}

struct Case {
  std::string schedule;
  CompositeMode mode;
  uint32_t n, width, height;
  Content content;
};

// Runs the schedule on n in-process ranks; rank r holds the layer at position order^-1(r).
Image runSchedule(const Case& c, const std::vector<Image>& frontToBack, const std::vector<int>& rankAtPosition,
                  LinkCounters* counters = nullptr, bool sparse = false) {
  std::vector<const Image*> layerOfRank(c.n);
  for (uint32_t p = 0; p < c.n; ++p) layerOfRank[size_t(rankAtPosition[p])] = &frontToBack[p];
  Image gathered;
  auto schedule = makeSchedule(c.schedule);
  std::mutex m;
  runInProcess(
      static_cast<int>(c.n),
      [&](Transport& t) {
        auto own = makeSchedule(c.schedule);  // one instance per rank, as on separate hosts
        CompositeJob job{.layer = layerOfRank[size_t(t.rank())],
                         .rankAtPosition = rankAtPosition,
                         .mode = c.mode,
                         .gatherRank = 0,
                         .sparse = sparse};
        CompositeResult r = own->run(t, job);
        if (t.rank() == 0) {
          std::lock_guard lock(m);
          gathered = std::move(*r.image);
        }
      },
      counters);
  return gathered;
}

TEST(Compositing, EveryScheduleModeCountAndSizeMatchesTheReference) {
  int cases = 0;
  for (const std::string& schedule : scheduleNames()) {
    for (CompositeMode mode : {CompositeMode::Over, CompositeMode::Depth}) {
      for (uint32_t n : {1u, 2u, 3u, 4u, 5u, 7u, 8u, 16u}) {
        for (auto [w, h] : {std::pair{13u, 11u}, std::pair{16u, 9u}, std::pair{5u, 3u}}) {
          const Case c{schedule, mode, n, w, h, Content::Opaque};
          std::vector<Image> layers;
          for (uint32_t p = 0; p < n; ++p)
            layers.push_back(makeLayer(w, h, p, c.content, mode == CompositeMode::Depth));
          std::vector<int> order(n);
          std::iota(order.begin(), order.end(), 0);
          std::rotate(order.begin(), order.begin() + n / 2, order.end());  // depth order != rank order
          const Image expected = convertImage(compositeReference(layers, mode), PixelFormat::Rgba8);
          for (const bool sparse : {false, true}) {
            const Image actual = runSchedule(c, layers, order, nullptr, sparse);
            const ImageDifference d = compareImages(expected, actual);
            ASSERT_TRUE(d.identical()) << schedule << " mode " << int(mode) << " n " << n << " " << w << "x" << h
                                       << (sparse ? " sparse" : "") << ": " << d.differingPixels << " pixels differ";
          }
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 6 * 2 * 8 * 3);
}

TEST(Compositing, DepthTiesGoToTheNearerPositionInEverySchedule) {
  // Four depth values only: most covered pixels tie with another layer's.
  for (const std::string& schedule : scheduleNames()) {
    for (uint32_t n : {3u, 8u}) {
      std::vector<Image> layers;
      for (uint32_t p = 0; p < n; ++p) {
        layers.push_back(makeLayer(17, 12, p, Content::Opaque, true));
        for (float& z : layers.back().depth())
          if (z < 1.0f) z = std::floor(z * 4.0f) / 4.0f;
      }
      std::vector<int> order(n);
      std::iota(order.rbegin(), order.rend(), 0);  // depth order reversed against rank order
      const Image expected = compositeReference(layers, CompositeMode::Depth);
      for (const bool sparse : {false, true}) {
        const Image actual =
            runSchedule({schedule, CompositeMode::Depth, n, 17, 12, Content::Opaque}, layers, order, nullptr, sparse);
        EXPECT_TRUE(compareImages(expected, actual).identical()) << schedule << " n " << n << (sparse ? " sparse" : "");
      }
    }
  }
}

TEST(Compositing, TranslucentLayersStayWithinOneStep) {
  // serial and direct-send composite in the reference's order (exact); ilca and
  // binary-swap associate differently, and 8-bit over rounds at each step.
  for (const std::string& schedule : scheduleNames()) {
    for (uint32_t n : {2u, 3u, 5u, 8u}) {
      std::vector<Image> layers;
      for (uint32_t p = 0; p < n; ++p) layers.push_back(makeLayer(17, 9, p + 40, Content::Translucent, false));
      std::vector<int> order(n);
      std::iota(order.begin(), order.end(), 0);
      const Image actual = runSchedule({schedule, CompositeMode::Over, n, 17, 9, Content::Translucent}, layers, order);
      const ImageDifference d = compareImages(compositeReference(layers, CompositeMode::Over), actual);
      // Active-pixel pieces composite exactly like dense ones.
      const Image sparse =
          runSchedule({schedule, CompositeMode::Over, n, 17, 9, Content::Translucent}, layers, order, nullptr, true);
      EXPECT_TRUE(compareImages(actual, sparse).identical()) << schedule << " sparse n " << n;
      const bool sameOrder = schedule == "serial" || schedule == "direct-send";
      if (sameOrder) {
        EXPECT_TRUE(d.identical()) << schedule << " n " << n;
      } else {
        EXPECT_LE(d.maxDifference, float(n) / 255.0f + 1e-6f) << schedule << " n " << n;
      }
    }
  }
}

TEST(Compositing, EmptyLayersAndOneLayer) {
  for (const std::string& schedule : scheduleNames()) {
    std::vector<Image> empty;
    for (uint32_t p = 0; p < 5; ++p) empty.push_back(makeLayer(9, 7, p, Content::Empty, false));
    const Image result = runSchedule({schedule, CompositeMode::Over, 5, 9, 7, Content::Empty}, empty, {0, 1, 2, 3, 4});
    EXPECT_EQ(result.coverage(), 0.0) << schedule;
    const std::vector<Image> one{makeLayer(9, 7, 3, Content::Translucent, false)};
    EXPECT_TRUE(
        compareImages(runSchedule({schedule, CompositeMode::Over, 1, 9, 7, Content::Translucent}, one, {0}), one[0])
            .identical());
  }
}

TEST(Compositing, OverMovesHalfTheBytesOfDepth) {
  for (const char* schedule : {"direct-send", "ilca", "binary-swap", "radix-k"}) {
    uint64_t bytes[2];
    for (CompositeMode mode : {CompositeMode::Over, CompositeMode::Depth}) {
      std::vector<Image> layers;
      for (uint32_t p = 0; p < 4; ++p) layers.push_back(makeLayer(64, 48, p, Content::Opaque, true));
      LinkCounters counters(4);
      runSchedule({schedule, mode, 4, 64, 48, Content::Opaque}, layers, {0, 1, 2, 3}, &counters);
      bytes[int(mode)] = counters.total();
    }
    // Depth pieces carry 8 bytes per pixel, over pieces 4; the gather (colour only) is the same.
    const uint64_t gather = 3 * 64 * 48 * 4 / 4 + 3 * 8;
    EXPECT_NEAR(double(bytes[1] - gather) / double(bytes[0] - gather), 2.0, 0.05) << schedule;
  }
}

TEST(Transport, LinkSpeedIsMeasuredBetweenRanksZeroAndOne) {
  std::vector<LinkSpeed> speeds(3);
  runInProcess(3, [&](Transport& t) { speeds[size_t(t.rank())] = measureLinkSpeed(t); });
  EXPECT_GT(speeds[0].latencyUs, 0);
  EXPECT_GT(speeds[0].gbps, 0);
  EXPECT_EQ(speeds[2].gbps, 0);  // not part of the measurement
  EXPECT_THROW(runInProcess(1, [](Transport& t) { measureLinkSpeed(t); }), Error);
}

TEST(Transport, MessagesSubgroupsAndFailures) {
  LinkCounters counters(4);
  runInProcess(
      4,
      [](Transport& t) {
        const uint8_t mine = static_cast<uint8_t>(t.rank());
        t.send((t.rank() + 1) % 4, 7, {&mine, 1});
        uint8_t got = 255;
        t.recv((t.rank() + 3) % 4, 7, {&got, 1});
        EXPECT_EQ(got, (t.rank() + 3) % 4);
        auto odd = t.subgroup({1, 3});
        EXPECT_EQ(odd != nullptr, t.rank() % 2 == 1);
        if (odd) {
          EXPECT_EQ(odd->size(), 2);
          EXPECT_EQ(odd->worldRank(odd->rank()), t.rank());
          uint8_t ping = 42, pong = 0;
          auto pending = odd->irecv(1 - odd->rank(), 1, {&pong, 1});
          odd->send(1 - odd->rank(), 1, {&ping, 1});
          pending->wait();
          EXPECT_EQ(pong, 42);
        }
      },
      &counters);
  EXPECT_EQ(counters.total(), 6u);
  EXPECT_EQ(counters.between(1, 3), 1u);
  EXPECT_EQ(counters.sentBy(0), 1u);
  // A rank that fails wakes the others instead of leaving them waiting; its error surfaces.
  try {
    runInProcess(3, [](Transport& t) {
      if (t.rank() == 2) throw Error(ErrorCode::Load, "rank 2 could not load the model");
      uint8_t x;
      t.recv(2, 1, {&x, 1});
    });
    FAIL() << "expected the error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank 2"), std::string::npos);
  }
  EXPECT_THROW(runInProcess(2,
                            [](Transport& t) {
                              uint8_t two[2] = {1, 2}, one;
                              if (t.rank() == 0)
                                t.send(1, 3, {two, 2});
                              else
                                t.recv(0, 3, {&one, 1});
                            }),
               Error);
}

TEST(Transport, WaitForFirstTakesMessagesInTheOrderTheyArrive) {
  std::vector<int> order;
  runInProcess(4, [&](Transport& t) {
    t.setReceiveTimeout(5);  // taking them in rank order would wait for rank 1 in vain
    if (t.rank() == 0) {
      std::vector<int> waiting{1, 2, 3};
      while (!waiting.empty()) {
        const int from = t.waitForFirst(waiting, 5);
        uint8_t got = 0;
        t.recv(from, 5, {&got, 1});
        EXPECT_EQ(got, from);
        order.push_back(from);
        waiting.erase(std::find(waiting.begin(), waiting.end(), from));
        const uint8_t next = 0;
        if (!waiting.empty()) t.send(waiting.back(), 6, {&next, 1});  // the highest rank left sends next
      }
      return;
    }
    if (t.rank() != 3) {  // 1 and 2 send only when rank 0 says so, 2 first
      uint8_t go;
      t.recv(0, 6, {&go, 1});
    }
    const uint8_t mine = uint8_t(t.rank());
    t.send(0, 5, {&mine, 1});
  });
  EXPECT_EQ(order, (std::vector<int>{3, 2, 1}));
  // A rank that never sends is named when the receive timeout runs out.
  try {
    runInProcess(3, [](Transport& t) {
      t.setReceiveTimeout(0.2);
      if (t.rank() == 0) t.waitForFirst(std::vector<int>{2, 1}, 5);
      if (t.rank() == 1) std::this_thread::sleep_for(std::chrono::milliseconds(400));
    });
    FAIL() << "expected a timeout";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank 2 did not answer rank 0"), std::string::npos) << e.what();
  }
}

TEST(Compositing, SparseEncodingSendsFewerBytesForMostlyEmptyLayers) {
  for (const std::string& schedule : scheduleNames()) {
    std::vector<Image> layers;
    for (uint32_t p = 0; p < 4; ++p) {
      Image layer = makeLayer(64, 48, p, Content::Opaque, false);
      for (uint32_t y = 0; y < 48; ++y)  // keep a band of 8 rows: 1/6 coverage
        if (y < 8 * p + 4 || y >= 8 * p + 12) std::memset(layer.pixel(0, y), 0, layer.rowBytes());
      layers.push_back(layer);
    }
    uint64_t bytes[2];
    for (const bool sparse : {false, true}) {
      LinkCounters counters(4);
      const Image out = runSchedule({schedule, CompositeMode::Over, 4, 64, 48, Content::Opaque}, layers, {0, 1, 2, 3},
                                    &counters, sparse);
      EXPECT_TRUE(compareImages(compositeReference(layers, CompositeMode::Over), out).identical()) << schedule;
      bytes[sparse] = counters.total();
    }
    EXPECT_LT(bytes[1], bytes[0] * 3 / 4) << schedule;
  }
}

TEST(StripSplit, BalancedBoundariesFollowTheWeight) {
  using detail::balancedBoundaries;
  // Two heavy bands in the middle: two strips cut between them, four give each a strip.
  const std::vector<uint64_t> middle{0, 0, 0, 10, 10, 0, 0, 0};
  EXPECT_EQ(balancedBoundaries(middle, 8, 2), (std::vector<uint32_t>{0, 4, 8}));
  EXPECT_EQ(balancedBoundaries(middle, 8, 4), (std::vector<uint32_t>{0, 3, 4, 4, 8}));
  // Nothing active: equal rows, as stripRows.
  EXPECT_EQ(balancedBoundaries(std::vector<uint64_t>(8, 0), 8, 3), (std::vector<uint32_t>{0, 2, 5, 8}));
  // Bands of several rows: boundaries fall on band starts, ordered, from 0 to the last row.
  std::vector<uint64_t> ramp(256);
  std::iota(ramp.begin(), ramp.end(), uint64_t{1});
  const std::vector<uint32_t> b = balancedBoundaries(ramp, 1000, 5);
  ASSERT_EQ(b.size(), 6u);
  EXPECT_EQ(b.front(), 0u);
  EXPECT_EQ(b.back(), 1000u);
  EXPECT_TRUE(std::is_sorted(b.begin(), b.end()));
  EXPECT_GT(b[1] - b[0], b[4] - b[3]) << "the light top gets the taller strip";
  // Cuts fall on band starts (rows * k / 256) and each strip is within one band of a fifth.
  const uint64_t total = 256 * 257 / 2;
  for (uint32_t s = 0; s < 5; ++s) {
    const uint32_t firstBand = (b[s] * 256 + 999) / 1000, endBand = (b[s + 1] * 256 + 999) / 1000;
    EXPECT_EQ(uint64_t{firstBand} * 1000 / 256, b[s]) << "boundary " << s << " is a band start";
    uint64_t weight = 0;
    for (uint32_t k = firstBand; k < endBand; ++k) weight += ramp[k];
    EXPECT_LE(std::abs(double(weight) - double(total) / 5), 256.0) << "strip " << s;
  }
  // More strips than rows: some strips are empty, none is inverted.
  const std::vector<uint32_t> many = balancedBoundaries({1, 1, 1}, 3, 7);
  EXPECT_TRUE(std::is_sorted(many.begin(), many.end()));
  EXPECT_EQ(many.back(), 3u);
}

TEST(Compositing, BalancedStripsMatchTheReferenceAndEvenOutWhatRanksReceive) {
  // Geometry only in the top quarter of the rows: equal rows give rank 0 nearly all of it.
  const uint32_t n = 4, w = 64, h = 96;
  std::vector<Image> layers;
  for (uint32_t p = 0; p < n; ++p) {
    Image layer = makeLayer(w, h, p, Content::Opaque, false);
    for (uint32_t y = h / 4; y < h; ++y) std::memset(layer.pixel(0, y), 0, layer.rowBytes());
    layers.push_back(layer);
  }
  const Image reference = compositeReference(layers, CompositeMode::Over);
  for (const std::string schedule : {"ilca", "direct-send"}) {
    uint64_t busiest[2] = {0, 0};
    for (const bool balance : {false, true}) {
      LinkCounters counters{int(n)};
      Image assembled(w, h);
      std::memset(assembled.bytes().data(), 0x5a, assembled.bytes().size());  // a row nobody owns would show
      std::vector<uint32_t> owners(h, 0);
      std::mutex m;
      runInProcess(
          int(n),
          [&](Transport& t) {
            const CompositeJob job{
                .layer = &layers[size_t(t.rank())], .gatherRank = -1, .sparse = true, .balanceRows = balance};
            CompositeResult r = makeSchedule(schedule)->run(t, job);
            std::lock_guard lock(m);
            if (!r.strip) return;
            pasteTile(assembled, *r.strip, 0, r.firstRow);
            for (uint32_t y = r.firstRow; y < r.firstRow + r.strip->height(); ++y) ++owners[y];
          },
          &counters);
      EXPECT_TRUE(std::all_of(owners.begin(), owners.end(), [](uint32_t o) { return o == 1; }))
          << "every row has one owner";
      EXPECT_TRUE(compareImages(reference, assembled).identical()) << schedule << " balance " << balance;
      for (int to = 0; to < int(n); ++to) {
        uint64_t received = 0;
        for (int from = 0; from < int(n); ++from) received += from == to ? 0 : counters.between(from, to);
        busiest[balance] = std::max(busiest[balance], received);
      }
    }
    EXPECT_LT(busiest[1], busiest[0] / 2) << schedule << ": the busiest rank receives less than half as much";
  }
  // Dense pieces cost their rows, and the other schedules cannot balance: both are
  // refused by name instead of silently running equal rows.
  for (const ScheduleInfo& info : scheduleRegistry()) {
    for (const bool sparse : {false, true}) {
      const bool can = info.capabilities.balancedRows && sparse;
      const CompositeJob job{.layer = &layers[0], .gatherRank = -1, .sparse = sparse, .balanceRows = true};
      if (can) {
        EXPECT_NO_THROW(checkScheduleCanRun(info.name, job)) << info.name;
        continue;
      }
      try {
        runInProcess(int(n), [&](Transport& t) {
          makeSchedule(info.name)->run(
              t, {.layer = &layers[size_t(t.rank())], .gatherRank = -1, .sparse = sparse, .balanceRows = true});
        });
        ADD_FAILURE() << info.name << " ran balanced rows" << (sparse ? "" : " with dense pieces");
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find(info.capabilities.balancedRows ? "need sparse" : "cannot balance"),
                  std::string::npos)
            << e.what();
      }
    }
  }
  EXPECT_EQ(makeSchedule("ilca")->capabilities().balancedRows, true);
  EXPECT_EQ(makeSchedule("ring")->capabilities().balancedRows, false);
}

TEST(Compositing, SparseEncodingRoundTripsAndRejectsCorruptMessages) {
  for (CompositeMode mode : {CompositeMode::Over, CompositeMode::Depth}) {
    const Image layer = makeLayer(23, 7, 3, Content::Translucent, mode == CompositeMode::Depth);
    const Image back = detail::decodeSparse(detail::encodeSparse(layer, mode), 23, 7, PixelFormat::Rgba8, mode);
    EXPECT_TRUE(compareImages(layer, back).identical());
    if (mode == CompositeMode::Depth) {
      EXPECT_EQ(compareImages(layer, back).depthDifferingPixels, 0u);
    }
  }
  const std::vector<std::vector<uint8_t>> corrupt{
      {},                                                      // no header
      {5, 0, 0, 0, 1, 0, 0, 0},                                // 5 runs announced, fewer present
      {1, 0, 0, 0, 0, 0, 0, 0, 200, 0, 0, 0},                  // 200 active pixels, no data
      {1, 0, 0, 0, 0xff, 0xff, 0, 0, 1, 0, 0, 0, 1, 2, 3, 4},  // run past the end of the piece
  };
  for (const auto& bytes : corrupt) {
    EXPECT_THROW(detail::decodeSparse(bytes, 4, 4, PixelFormat::Rgba8, CompositeMode::Over), Error);
  }
}

TEST(Compositing, MergingRunsInFrontEqualsCombine) {
  for (CompositeMode mode : {CompositeMode::Over, CompositeMode::Depth}) {
    const bool depth = mode == CompositeMode::Depth;
    const Image front = makeLayer(67, 9, 5, Content::Translucent, depth);
    Image back = makeLayer(67, 9, 6, Content::Translucent, depth);
    if (depth) {  // pixels that are not nearer than an empty front pixel: an empty front wins the tie
      back.pixel(3, 0)[0] = 9;
      back.depth()[3] = 1.0f;
      back.pixel(4, 0)[1] = 9;
      back.depth()[4] = 1.5f;
      back.depth()[5] = std::nanf("");
    }
    const Image expected = detail::combine(front, back, mode);
    detail::mergeInFront(detail::encodeSparse(front, mode), back, mode);
    EXPECT_TRUE(compareImages(expected, back).identical());
    if (depth) EXPECT_EQ(compareImages(expected, back).depthDifferingPixels, 0u);
  }
}

TEST(Compositing, RadixKWithExplicitVectors) {
  for (const std::vector<uint32_t>& k :
       {std::vector<uint32_t>{2, 3}, std::vector<uint32_t>{3, 2}, std::vector<uint32_t>{6}}) {
    std::vector<Image> layers;
    for (uint32_t p = 0; p < 6; ++p) layers.push_back(makeLayer(11, 13, p, Content::Opaque, false));
    Image gathered;
    std::mutex m;
    runInProcess(6, [&](Transport& t) {
      CompositeResult r = makeRadixKSchedule(k)->run(t, {.layer = &layers[size_t(t.rank())], .gatherRank = 0});
      if (t.rank() == 0) {
        std::lock_guard lock(m);
        gathered = std::move(*r.image);
      }
    });
    EXPECT_TRUE(compareImages(compositeReference(layers, CompositeMode::Over), gathered).identical()) << k.size();
  }
  const Image layer = makeLayer(4, 4, 0, Content::Opaque, false);
  EXPECT_THROW(runInProcess(4, [&](Transport& t) { makeRadixKSchedule({3})->run(t, {.layer = &layer}); }), Error);
}

TEST(Compositing, BadJobsAreErrors) {
  const Image layer = makeLayer(4, 4, 0, Content::Opaque, false);
  EXPECT_THROW(runInProcess(2,
                            [&](Transport& t) {
                              makeSchedule("ilca")->run(t, {.layer = &layer, .rankAtPosition = {0, 0}});
                            }),
               Error);
  EXPECT_THROW(
      runInProcess(
          1, [&](Transport& t) { makeSchedule("ilca")->run(t, {.layer = &layer, .mode = CompositeMode::Depth}); }),
      Error);
  EXPECT_THROW(makeSchedule("tree"), Error);
}

}  // namespace
}  // namespace sb

namespace sb {
namespace {

// Runs of empty pixels that start and end on and around the 64-pixel words of the mask.
TEST(ActivePixels, RunsAcrossMaskWordsRoundTripExactly) {
  for (CompositeMode mode : {CompositeMode::Over, CompositeMode::Depth}) {
    for (uint32_t width : {1u, 63u, 64u, 65u, 200u}) {
      Image piece(width, 3, PixelFormat::Rgba8);
      std::vector<float>& depth = piece.depth();
      uint64_t state = width * 7919u + 1;
      uint64_t pixel = 0;
      bool active = false;
      while (pixel < piece.pixelCount()) {  // alternating runs of 1..130 pixels
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        const uint64_t length = 1 + (state >> 33) % 130;
        for (uint64_t i = pixel; i < std::min<uint64_t>(pixel + length, piece.pixelCount()); ++i) {
          if (!active) continue;
          piece.bytes()[4 * i + (i % 4)] = uint8_t(1 + i % 250);  // one non-zero channel is enough to be active
          depth[i] = 0.25f + float(i % 7) * 0.1f;
        }
        pixel += length;
        active = !active;
      }
      if (mode == CompositeMode::Depth) depth[0] = 0.5f;  // colour zero but nearer than far: active in depth mode
      const std::vector<uint8_t> bytes = detail::encodeSparse(piece, mode);
      const Image back = detail::decodeSparse(bytes, width, 3, PixelFormat::Rgba8, mode);
      Image expected = piece;
      if (mode == CompositeMode::Over) expected.clearDepth();
      EXPECT_TRUE(compareImages(expected, back).identical()) << width << " mode " << int(mode);
      if (mode == CompositeMode::Depth) {
        EXPECT_EQ(back.depth(), piece.depth()) << width;
      }
    }
  }
}

}  // namespace
}  // namespace sb
