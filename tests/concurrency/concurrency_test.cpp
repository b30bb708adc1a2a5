// What may run at once on one pa::deformer::Layer (the contract of pointanim.h and
// docs/reliability.md): evaluations of several frames in parallel on one bound layer are safe
// (evaluate is const and leases its own buffers) and give bit for bit the serial results;
// edits are serialised by the host against every other call (here a shared_mutex: evaluations
// share it, edits take it alone), and then every evaluation sees a whole state, before or after
// an edit, never a mix. ThreadSanitizer runs these tests in CI (scripts/ci-sanitizers.sh).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <shared_mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"
#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::WorldEdit;
using Vec3 = glm::vec3;
using pa::test::same_bits;

constexpr unsigned kThreads = 4;

// The skinned pose of frame f: the tube bent at its middle by an angle growing with f.
std::vector<Vec3> pose(const pa::test::TestMesh& tube, int frame) {
  return pa::test::bend_positions(tube.positions, {1.0f, 0.02f * static_cast<float>(frame), 0.4f});
}

// An edit at `frame` moving every 7th vertex (starting at `first`) by `lift` along +Y.
WorldEdit lift_edit(const std::vector<Vec3>& skinned, int frame, uint32_t first, float lift) {
  WorldEdit edit;
  edit.frame = frame;
  for (uint32_t v = first; v < skinned.size(); v += 7) {
    edit.vertices.push_back(v);
    edit.displayed.push_back(skinned[v] + Vec3(0.0f, lift, 0.0f));
  }
  return edit;
}

struct Fixture {
  pa::test::TestMesh tube = pa::test::make_tube(24, 16, 0.25f, 2.0f);
  Layer layer{tube.topology};
  std::vector<std::vector<Vec3>> poses;
  Fixture() {
    layer.bind(tube.positions);
    for (int f = 0; f <= 40; ++f)
      poses.push_back(pose(tube, f));
    layer.apply_edit(lift_edit(poses[5], 5, 0, 0.05f), poses[5]);
    layer.apply_edit(lift_edit(poses[20], 20, 3, -0.04f), poses[20]);
    layer.apply_edit(lift_edit(poses[35], 35, 1, 0.03f), poses[35]);
  }
};

TEST(Concurrency, FramesEvaluatedInParallelOnOneLayerMatchTheSerialResults) {
  Fixture fx;
  const size_t frames = fx.poses.size();
  std::vector<std::vector<Vec3>> serial(frames, std::vector<Vec3>(fx.tube.positions.size()));
  for (size_t f = 0; f < frames; ++f)
    fx.layer.evaluate(static_cast<double>(f) + 0.25, fx.poses[f], serial[f]);

  std::vector<std::vector<Vec3>> parallel(frames, std::vector<Vec3>(fx.tube.positions.size()));
  const Layer& shared = fx.layer;  // only const calls while the threads run
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Interleaved frames, backwards on odd threads, so that neighbouring frames overlap.
      for (size_t k = 0; k < frames; ++k) {
        const size_t f = (t % 2 == 0) ? k : frames - 1 - k;
        if (f % kThreads == t)
          shared.evaluate(static_cast<double>(f) + 0.25, fx.poses[f], parallel[f]);
      }
    });
  }
  for (std::thread& thread : threads)
    thread.join();
  for (size_t f = 0; f < frames; ++f)
    EXPECT_TRUE(same_bits(serial[f], parallel[f])) << "frame " << f;
  // The keys moved something: the test would notice a lost offset.
  EXPECT_FALSE(same_bits(serial[5], fx.poses[5]));
}

TEST(Concurrency, EditsSerialisedAgainstEvaluationsAreSeenWholeOrNotAtAll) {
  Fixture fx;
  constexpr int kEdits = 6;
  constexpr int kFrame = 12;
  std::vector<WorldEdit> edits;
  for (int e = 0; e < kEdits; ++e)
    edits.push_back(lift_edit(fx.poses[kFrame], kFrame, static_cast<uint32_t>(e),
                              0.01f * static_cast<float>(e + 1)));

  // The state after each number of edits, computed serially on a copy.
  std::vector<std::vector<Vec3>> states;
  {
    Layer copy(fx.tube.topology);
    copy.bind(fx.tube.positions);
    copy.load_json(fx.layer.to_json(), "copy");
    for (int e = 0; e <= kEdits; ++e) {
      std::vector<Vec3> out(fx.tube.positions.size());
      copy.evaluate(kFrame, fx.poses[kFrame], out);
      states.push_back(out);
      if (e < kEdits)
        copy.apply_edit(edits[static_cast<size_t>(e)], fx.poses[kFrame]);
    }
  }

  // A bounded number of evaluations per reader (no loop waits for the writer: glibc's
  // shared_mutex may prefer readers, and a reader loop until "done" could starve the writer).
  constexpr int kRounds = 40;
  std::shared_mutex layer_lock;
  std::atomic<int> torn{0}, observed{0};
  std::vector<std::thread> readers;
  for (unsigned t = 0; t + 1 < kThreads; ++t) {
    readers.emplace_back([&] {
      std::vector<Vec3> out(fx.tube.positions.size());
      for (int round = 0; round < kRounds; ++round) {
        {
          std::shared_lock lock(layer_lock);
          fx.layer.evaluate(kFrame, fx.poses[kFrame], out);
        }
        bool whole = false;
        for (const std::vector<Vec3>& state : states)
          whole = whole || same_bits(state, out);
        torn += whole ? 0 : 1;
        ++observed;
        std::this_thread::yield();
      }
    });
  }
  std::thread writer([&] {
    for (const WorldEdit& edit : edits) {
      {
        std::unique_lock lock(layer_lock);
        fx.layer.apply_edit(edit, fx.poses[kFrame]);
      }
      std::this_thread::yield();
    }
  });
  writer.join();
  for (std::thread& reader : readers)
    reader.join();

  EXPECT_EQ(observed.load(), static_cast<int>(kThreads - 1) * kRounds);
  EXPECT_EQ(torn.load(), 0) << "of " << observed.load() << " evaluations";
  std::vector<Vec3> final_state(fx.tube.positions.size());
  fx.layer.evaluate(kFrame, fx.poses[kFrame], final_state);
  EXPECT_TRUE(same_bits(final_state, states.back()));
  EXPECT_FALSE(same_bits(states.front(), states.back()));
}

}  // namespace
