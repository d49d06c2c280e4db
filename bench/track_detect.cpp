// SPDX-License-Identifier: MIT
/// @file Detection and refinement speed (target: 200 frames/s of 1024 x 1024 16-bit
/// frames with about 400 particles, one core). The frame is a synthetic-camera frame (default
/// camera: 12 px per sigma, Gaussian spots of 2.4 px, shot and read noise) of 400 particles at
/// random positions, rendered once; only detect() is timed.
#include <benchmark/benchmark.h>

#include "core/rng.hpp"
#include "track/detect.hpp"
#include "track/render.hpp"

namespace {

granshock::track::Image make_frame(int n) {
  using namespace granshock;
  Config cfg = Config::parse("", "bench");
  track::CameraParams cam = track::CameraParams::parse(cfg, 0.1, 1.2);
  Rng rng(RngPurpose::camera_noise, 42, 0);
  std::vector<track::CameraParticle> ps;
  double x0, y0, x1, y1;
  cam.cal.to_sigma(0, 1023, x0, y0);
  cam.cal.to_sigma(1023, 0, x1, y1);
  for (int i = 0; i < n; ++i)
    ps.push_back({x0 + rng.uniform() * (x1 - x0), y0 + rng.uniform() * (y1 - y0), 0.8, 0.0, -1000.0,
                  static_cast<std::uint64_t>(i)});
  return track::render_frame(ps, cam, rng);
}

void BM_Detect(benchmark::State& state) {
  const auto img = make_frame(static_cast<int>(state.range(0)));
  using granshock::track::DetectParams;
  DetectParams p;
  p.refine = state.range(1) ? DetectParams::Refine::gaussian : DetectParams::Refine::centroid;
  std::size_t found = 0;
  for (auto _ : state) {
    auto f = granshock::track::detect(img, p);
    found = f.size();
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["features"] = static_cast<double>(found);
  state.SetLabel(granshock::track::refine_name(p.refine));
}
BENCHMARK(BM_Detect)->Args({400, 0})->Args({400, 1})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
