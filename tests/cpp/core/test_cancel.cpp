// Cancellation and the memory cap at the largest allowed resolution. Like OpenVDB's
// testInterrupt: a worker thread runs the pipeline at resolution 512, another thread cancels
// it through the CancelToken, and the call must unwind with CancelledError within 1 s -- in
// every stage, not only between stages. A Blender user pressing Esc must never wait on a
// 512^3 loop that does not look at the token.
//
// The latency asserted is the CPU time the process spends between cancel() and the return
// (all threads; the cancelling thread only waits). On a dedicated machine that bounds the wall
// time; on a shared, overloaded one (2 cores, many builds) the wall time can be many times
// larger for reasons that have nothing to do with the code, so wall time is printed and only
// checked against a generous hang limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/io/mesh_io.h"
#include "skelform/parts/pipeline.h"
#include "skelform/core/progress.h"
#include "skelform/voxel/voxelize.h"

namespace skelform {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The promise is 1 s, asserted as is in the normal (Release) build. ASan/UBSan make the same
// loops about 3x slower, so the sanitizer build (scripts/sanitize.sh) allows 3 s.
#if defined(__SANITIZE_ADDRESS__)
#define SKELFORM_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SKELFORM_TEST_SANITIZED 1
#endif
#endif
#ifdef SKELFORM_TEST_SANITIZED
constexpr double kMaxCancelCpuSeconds = 3.0;
#else
constexpr double kMaxCancelCpuSeconds = 1.0;
#endif
constexpr double kMaxCancelWallSeconds = 20.0;  // a hang, whatever the machine load

// The bundled procedural quadruped (samples/, redistributable): legs, head and tail, so every
// stage has real work at 512.
const TriangleMesh& quadruped() {
  static const TriangleMesh mesh = [] {
    const std::filesystem::path p =
        std::filesystem::path(__FILE__).parent_path().parent_path().parent_path().parent_path() / "samples" /
        "quadruped.obj";
    return triangulate(read_mesh_file(p.string()));
  }();
  return mesh;
}

DecomposeOptions options_512() {
  DecomposeOptions o;
  o.voxelize.resolution = 512;
  return o;
}

struct CancelRun {
  bool reached = false;        // the trigger stage reported progress
  bool cancelled = false;      // decompose_mesh threw CancelledError
  bool finished = false;       // decompose_mesh returned normally
  std::string other_error;     // any other exception
  double latency_s = -1.0;     // CPU seconds from cancel() to decompose_mesh returning
  double wall_s = -1.0;        // wall seconds for the same
  std::set<std::string> stages;
};

// Runs the 512 pipeline on a worker; once `trigger_stage` reports progress (or, with an empty
// trigger, after `delay`), waits `delay` more so the stage is inside its loops, then cancels
// from this thread and measures how long the worker takes to come back.
CancelRun cancel_during(const std::string& trigger_stage, std::chrono::milliseconds delay,
                        double reach_timeout_s = 600.0, const DecomposeOptions& options = options_512()) {
  CancelRun run;
  CancelToken token;
  std::mutex m;
  std::condition_variable cv;
  bool triggered = false, done = false;
  Progress progress;
  progress.cancel = &token;
  progress.callback = [&](const std::string& stage, double) {
    std::lock_guard<std::mutex> lock(m);
    run.stages.insert(stage);
    if (!triggered && (trigger_stage.empty() || stage == trigger_stage)) {
      triggered = true;
      cv.notify_all();
    }
  };
  Clock::time_point cancel_time;
  double cancel_cpu = 0.0;
  std::thread worker([&] {
    try {
      decompose_mesh(quadruped().view(), options, progress);
      run.finished = true;
    } catch (const CancelledError&) {
      run.cancelled = true;
    } catch (const std::exception& e) {
      run.other_error = e.what();
    }
    std::lock_guard<std::mutex> lock(m);
    done = true;
    cv.notify_all();
  });
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, std::chrono::duration<double>(reach_timeout_s), [&] { return triggered || done; });
    run.reached = triggered;
  }
  std::this_thread::sleep_for(delay);
  cancel_time = Clock::now();
  cancel_cpu = process_cpu_seconds();
  token.cancel();
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return done; });
  }
  run.latency_s = process_cpu_seconds() - cancel_cpu;
  run.wall_s = seconds_since(cancel_time);
  worker.join();
  return run;
}

TEST(Cancel, PreCancelledTokenReturnsAtOnce) {
  CancelToken token;
  token.cancel();
  Progress progress;
  progress.cancel = &token;
  const auto t0 = Clock::now();
  const double cpu0 = process_cpu_seconds();
  EXPECT_THROW(decompose_mesh(quadruped().view(), options_512(), progress), CancelledError);
  EXPECT_LT(process_cpu_seconds() - cpu0, kMaxCancelCpuSeconds);
  EXPECT_LT(seconds_since(t0), kMaxCancelWallSeconds);
}

// Cancels at fixed delays after the start: early in voxelization and wherever the run is.
TEST(Cancel, FromAnotherThreadWithinOneSecondAtResolution512) {
  for (int ms : {0, 30, 250, 1000}) {
    SCOPED_TRACE("cancel after " + std::to_string(ms) + " ms");
    const CancelRun run = cancel_during("", std::chrono::milliseconds(ms));
    std::printf("[cancel] after %4d ms: latency %.3f s CPU (%.3f s wall), cancelled %d\n", ms, run.latency_s,
                run.wall_s, int(run.cancelled));
    EXPECT_TRUE(run.other_error.empty()) << run.other_error;
    EXPECT_TRUE(run.cancelled) << "the pipeline finished instead of stopping";
    EXPECT_LT(run.latency_s, kMaxCancelCpuSeconds);
    EXPECT_LT(run.wall_s, kMaxCancelWallSeconds);
  }
}

// Cancels inside every stage that reports progress: each long loop must poll the token.
TEST(Cancel, InsideEveryStageAtResolution512) {
  // Discover the stage names the pipeline reports (an uncancelled run at a small resolution).
  std::vector<std::string> order;
  {
    Progress p;
    p.callback = [&](const std::string& stage, double) {
      if (order.empty() || order.back() != stage)
        if (std::find(order.begin(), order.end(), stage) == order.end()) order.push_back(stage);
    };
    // Votes coarser than the run, so that the chosen frame's own stages report after "orient"
    // (at or below vote_resolution the winning vote is the result and only "orient" reports).
    DecomposeOptions o;
    o.voxelize.resolution = 48;
    o.vote_resolution = 24;
    decompose_mesh(quadruped().view(), o, p);
  }
  ASSERT_GE(order.size(), 3u) << "the pipeline should report progress for each of its stages";
  for (const std::string& stage : order) {
    SCOPED_TRACE("stage " + stage);
    // The frame votes (stage "orient") run the same stages once per ordering of the shape's
    // axes; past "orient", one frame reaches every stage's own cancel points without paying
    // for six decompositions at 512 first (under ASan that alone outlasts the test's time).
    // In "orient" the votes run at 256 (not the default coarse vote_resolution), two at once:
    // the cancel must reach the vote on the other thread too.
    DecomposeOptions o = options_512();
    if (stage != "orient") o.frame_votes = 1;
    if (stage == "orient") o.vote_resolution = 256;
    const CancelRun run = cancel_during(stage, std::chrono::milliseconds(20), 600.0, o);
    std::printf("[cancel] in stage %-14s reached %d: latency %.3f s CPU (%.3f s wall), cancelled %d, finished %d\n",
                stage.c_str(), int(run.reached), run.latency_s, run.wall_s, int(run.cancelled), int(run.finished));
    EXPECT_TRUE(run.other_error.empty()) << run.other_error;
    ASSERT_TRUE(run.reached) << "stage " << stage << " never reported progress at 512";
    // A stage may legitimately end within the 20 ms before the cancel (then a later stage or
    // the end of the pipeline sees it): the promise is only "stops within 1 s".
    EXPECT_TRUE(run.cancelled || run.finished);
    EXPECT_LT(run.latency_s, kMaxCancelCpuSeconds);
    EXPECT_LT(run.wall_s, kMaxCancelWallSeconds);
  }
}

// The memory cap is checked from an estimate before any grid is allocated: at 512 with a cap
// below the size of the occupancy grid alone, the refusal is immediate and says what to do.
TEST(MemoryCap, RefusesResolution512WithSmallCap) {
  DecomposeOptions o = options_512();
  const GridGeometry g = voxel_grid_geometry(quadruped().view(), o.voxelize);
  o.voxelize.memory_limit_bytes = g.size() / 2;  // less than one byte per cell
  std::printf("[memory-cap] grid %d x %d x %d, cap %zu bytes\n", g.dims[0], g.dims[1], g.dims[2],
              o.voxelize.memory_limit_bytes);
  const double cpu0 = process_cpu_seconds();
  try {
    decompose_mesh(quadruped().view(), o);
    FAIL() << "expected ResourceLimitError";
  } catch (const ResourceLimitError& e) {
    EXPECT_LT(process_cpu_seconds() - cpu0, 1.0) << "refusal must come before the work, not after";
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos)
        << "the message says what to change: " << e.what();
    std::printf("[memory-cap] %s\n", e.what());
  }
  VoxelizeOptions v;
  v.resolution = 512;
  v.memory_limit_bytes = std::size_t(1) << 20;
  EXPECT_THROW(voxelize_mesh(quadruped().view(), v), ResourceLimitError);
}

// The default cap (4 GB) admits 512 for this model, i.e. the estimate is not absurdly high.
TEST(MemoryCap, DefaultCapAdmitsResolution512Estimate) {
  const GridGeometry g = voxel_grid_geometry(quadruped().view(), options_512().voxelize);
  EXPECT_LE(std::max({g.dims[0], g.dims[1], g.dims[2]}), 512 + 2 * options_512().voxelize.border + 2);
}

}  // namespace
}  // namespace skelform
