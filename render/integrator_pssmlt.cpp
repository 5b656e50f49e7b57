#include "integrator_pssmlt.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "error.h"
#include "hash.h"
#include "progress.h"
#include "sampler.h"
#include "scene.h"
#include "shading.h"

namespace kiln {

PathSample PssmltIntegrator::sample(const Scene&, const Ray&, Sampler&, uint64_t&) const {
  throw Error("pssmlt renders the whole film; it needs kiln's renderer (renderFilm)");
}

namespace {

double unitDouble(uint64_t h) {
  return double(h >> 11) * 0x1p-53;
}

// The primary sample vector of one chain, mutated lazily: a number is only
// brought up to the current iteration when the estimator asks for it
// (Kelemen et al. 2002; the bookkeeping of pbrt-v3's MLTSampler).
class PrimarySampleSampler final : public Sampler {
 public:
  PrimarySampleSampler(uint64_t seed, uint64_t stream, float largeStep, float sigma)
      : Sampler(seed, 1), stream_(stream), pLarge_(largeStep), sigma_(sigma) {}
  std::unique_ptr<Sampler> clone() const override {
    return std::make_unique<PrimarySampleSampler>(*this);
  }
  std::string name() const override { return "primary-sample"; }
  float get1D() override {
    const size_t i = dimension_++;
    ready(i);
    return float(std::min(x_[i].value, 0x1.fffffep-1));
  }
  Vec2 get2D() override {
    const float a = get1D();
    return {a, get1D()};
  }
  void startIteration() {
    ++iteration_;
    large_ = uniform() < pLarge_;
  }
  void accept() {
    if (large_) lastLarge_ = iteration_;
  }
  void reject() {
    for (Value& x : x_)
      if (x.modified == iteration_) {
        x.value = x.backup;
        x.modified = x.backupModified;
      }
    --iteration_;
  }
  double uniform() { return unitDouble(hash4(seed_, stream_, counter_++, 0x4d4c54)); }

 private:
  struct Value {
    double value = 0, backup = 0;
    uint64_t modified = 0, backupModified = 0;
  };
  void ready(size_t i) {
    if (i >= x_.size()) x_.resize(i + 1);
    Value& x = x_[i];
    if (x.modified < lastLarge_) {  // untouched since the last accepted large step
      x.value = uniform();
      x.modified = lastLarge_;
    }
    x.backup = x.value;
    x.backupModified = x.modified;
    if (large_) {
      x.value = uniform();
    } else {
      // The small steps this number missed, folded into one normal step.
      const double steps = double(iteration_ - x.modified);
      const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
      const double normal = std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
      x.value += normal * double(sigma_) * std::sqrt(steps);
      x.value -= std::floor(x.value);
    }
    x.modified = iteration_;
  }
  uint64_t stream_;
  float pLarge_, sigma_;
  std::vector<Value> x_;
  uint64_t iteration_ = 0, lastLarge_ = 0, counter_ = 0;
  bool large_ = true;  // the first evaluation draws every number afresh
};

struct State {
  std::vector<PixelSplat> contributions;
  double luminance = 0;
};

PixelFilter boxFilter() {
  PixelFilter f;
  f.kind = PixelFilter::Kind::Box;
  f.radius = 0.5f;
  return f;
}

// One bdpt sample from the sampler's numbers: the film position from the
// first two, everything it adds to the image, and its total luminance.
State evaluate(const Scene& scene, const BidirectionalIntegrator& bdpt, const PixelFilter& box,
               Sampler& sampler, uint64_t& rays) {
  sampler.startSample(0, 0);
  const Vec2 u = sampler.get2D();
  const int w = scene.width(), h = scene.height();
  const float fx = u.x * float(w), fy = u.y * float(h);
  const int px = std::min(w - 1, int(fx)), py = std::min(h - 1, int(fy));
  State s;
  const PathSample own =
      bdpt.sampleWithFilter(scene, scene.camera().generateRay(fx, fy), FilmSample{px, py, fx, fy},
                            box, sampler, s.contributions, rays);
  s.contributions.push_back({uint32_t(py) * uint32_t(w) + uint32_t(px), own.L});
  for (const PixelSplat& c : s.contributions) s.luminance += double(luminance(c.L));
  return s;
}

// The features of a pixel's first non-delta hit, from one jittered ray
// (MLT's paths do not belong to pixels).
PathSample features(const Scene& scene, int x, int y, Sampler& sampler, uint64_t& rays) {
  PathSample out;
  CameraPath path(out, rays);
  const Vec2 off = sampler.get2D();
  Ray ray = scene.camera().generateRay(float(x) + off.x, float(y) + off.y);
  Color beta(1);
  RussianRoulette never;
  never.depth = 1 << 30;
  for (int depth = 0; depth < 16; ++depth) {
    Hit hit;
    const auto sp = path.trace(scene, ray, hit);
    if (!sp || !sp->bsdf->isDelta()) break;
    BSDFSample bs;
    if (!scatterByBSDF(never, hit, *sp, sampler, depth, beta, ray, bs)) break;
  }
  return out;
}

// The luminance of `count` independent bdpt samples on the film, sample i from
// the primary-sample stream i (which a chain starting there replays).
std::vector<double> bootstrapLuminance(const Scene& scene, const BidirectionalIntegrator& bdpt,
                                       uint64_t seed, int count, float largeStep, float sigma,
                                       tbb::task_arena& arena, std::atomic<uint64_t>& rays) {
  const PixelFilter box = boxFilter();
  std::vector<double> lum(static_cast<size_t>(count));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, count, 256),
                      [&](const tbb::blocked_range<int>& r) {
                        uint64_t localRays = 0;
                        for (int i = r.begin(); i != r.end(); ++i) {
                          PrimarySampleSampler s(seed, uint64_t(i), largeStep, sigma);
                          lum[size_t(i)] = evaluate(scene, bdpt, box, s, localRays).luminance;
                        }
                        rays += localRays;
                      });
  });
  return lum;
}

}  // namespace

double PssmltIntegrator::bootstrap(const Scene& scene, uint64_t seed, int count, double* stdError,
                                   int threads) const {
  BidirectionalIntegrator bdpt;
  bdpt.maxDepth = maxDepth;
  bdpt.rr = rr;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  std::atomic<uint64_t> rays{0};
  const std::vector<double> lum =
      bootstrapLuminance(scene, bdpt, seed, count, largeStep, sigma, arena, rays);
  double sum = 0, sum2 = 0;
  for (double l : lum) sum += l, sum2 += l * l;
  const double mean = sum / count;
  if (stdError)
    *stdError = count > 1 ? std::sqrt(std::max(0.0, sum2 / count - mean * mean) / (count - 1)) : 0;
  return mean;
}

RenderStats PssmltIntegrator::render(const Scene& scene, uint64_t seed, Film& film,
                                     const RenderOptions& opt) const {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  const int w = film.width(), h = film.height();
  if (opt.samplesPerPixel)
    throw Error(
        "pssmlt renders whole-image passes; it cannot follow a sample map (adaptive "
        "sampling); use --integrator path");
  if (chains < 2 || chains % 2) throw Error("pssmlt: chains must be an even number, at least 2");
  const uint64_t first = film.taken(0, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (film.taken(x, y) != first)
        throw Error("pssmlt needs every pixel at the same sample count");
  if (first % 2)
    throw Error(
        "pssmlt adds two samples per pass (one per half of its chains); the film holds "
        "an odd count");
  BidirectionalIntegrator bdpt;
  bdpt.maxDepth = maxDepth;
  bdpt.rr = rr;
  const PixelFilter box = boxFilter();
  const int passes = (std::max(opt.spp, 1) + 1) / 2;
  const uint64_t pixels = uint64_t(w) * h;
  const int nBoot =
      bootstrapSamples > 0 ? bootstrapSamples : int(std::min<uint64_t>(pixels, 1 << 24));
  RenderStats stats;
  std::atomic<uint64_t> rays{0};
  std::atomic<bool> stop{false};
  auto shouldStop = [&] {
    if (stop.load(std::memory_order_relaxed)) return true;
    if ((opt.cancel && opt.cancel->load()) || (opt.timeLimit > 0 && elapsed() > opt.timeLimit))
      stop = true;
    return stop.load();
  };
  tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);

  // The bootstrap: b, and each chain's start chosen by luminance.
  const uint64_t rejectedBefore = film.rejectedSamples();
  const std::vector<double> lum =
      bootstrapLuminance(scene, bdpt, seed, nBoot, largeStep, sigma, arena, rays);
  std::vector<double> cdf(lum.size());
  double total = 0;
  for (size_t i = 0; i < lum.size(); ++i) cdf[i] = total += lum[i];
  const double b = total / nBoot;

  struct Chain {
    PrimarySampleSampler sampler;
    State current;
    std::vector<PixelSplat> splats;  // this pass's, weighted
    uint64_t accepts = 0, proposals = 0;
  };
  std::vector<Chain> chain;
  chain.reserve(size_t(chains));
  for (int c = 0; c < chains; ++c) {
    size_t idx = 0;
    if (total > 0) {
      const double u = unitDouble(hash4(seed, uint64_t(c), 0x5354415254ULL, 0)) * total;
      idx = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
      idx = std::min(idx, cdf.size() - 1);
    }
    chain.push_back({PrimarySampleSampler(seed, idx, largeStep, sigma), State{}, {}});
  }
  arena.execute([&] {
    tbb::parallel_for(0, chains, [&](int c) {
      uint64_t localRays = 0;
      chain[size_t(c)].current = evaluate(scene, bdpt, box, chain[size_t(c)].sampler, localRays);
      rays += localRays;
    });
  });

  const uint64_t perChain = std::max<uint64_t>(1, pixels / uint64_t(chains));
  // A half's pass image: W H b over its mutations, times the splatted weights.
  const double scale = double(pixels) * b / double(perChain * uint64_t(chains / 2));
  Progress progress("render", uint64_t(passes) * perChain * uint64_t(chains), opt.progress);
  std::vector<double> half[2] = {std::vector<double>(pixels * 3), std::vector<double>(pixels * 3)};
  std::vector<PathSample> feature(pixels);
  auto featureSampler = createSampler("independent", seed ^ 0x66656174ULL, 1);
  int done = 0;
  double secondsPerPass = 0;
  while (done < passes && !shouldStop()) {
    if (opt.timeLimit > 0 && done > 0 && elapsed() + secondsPerPass > opt.timeLimit) {
      stats.stoppedEarly = true;
      break;
    }
    const double passStart = elapsed();
    const uint64_t index = first + 2 * uint64_t(done);
    arena.execute([&] {
      tbb::parallel_for(0, chains, [&](int c) {
        Chain& ch = chain[size_t(c)];
        ch.splats.clear();
        uint64_t localRays = 0;
        for (uint64_t m = 0; m < perChain; ++m) {
          if ((m & 255) == 0 && shouldStop()) return;
          ch.sampler.startIteration();
          State proposed = evaluate(scene, bdpt, box, ch.sampler, localRays);
          const double a = ch.current.luminance > 0
                               ? std::min(1.0, proposed.luminance / ch.current.luminance)
                               : 1.0;
          // Expected values: the current state with 1 - a, the proposal with a.
          if (ch.current.luminance > 0 && a < 1)
            for (const PixelSplat& s : ch.current.contributions)
              ch.splats.push_back({s.pixel, s.L * float((1 - a) / ch.current.luminance)});
          if (proposed.luminance > 0 && a > 0)
            for (const PixelSplat& s : proposed.contributions)
              ch.splats.push_back({s.pixel, s.L * float(a / proposed.luminance)});
          ++ch.proposals;
          if (ch.sampler.uniform() < a) {
            ch.sampler.accept();
            ch.current = std::move(proposed);
            ++ch.accepts;
          } else {
            ch.sampler.reject();
          }
        }
        rays += localRays;
        progress.advance(perChain);
      });
      // The features, one jittered first hit per pixel and pass.
      tbb::parallel_for(0, h, [&](int y) {
        auto smp = featureSampler->clone();
        uint64_t localRays = 0;
        for (int x = 0; x < w; ++x) {
          const uint32_t p = uint32_t(y) * uint32_t(w) + uint32_t(x);
          smp->startSample(p, index);
          feature[p] = features(scene, x, y, *smp, localRays);
        }
        rays += localRays;
      });
    });
    if (stop) break;  // a cut pass is dropped whole
    for (auto& buf : half) std::fill(buf.begin(), buf.end(), 0.0);
    for (int c = 0; c < chains; ++c)
      for (const PixelSplat& s : chain[size_t(c)].splats)
        for (int k = 0; k < 3; ++k) half[c < chains / 2 ? 0 : 1][s.pixel * 3 + k] += double(s.L[k]);
    // Two film samples per pass: whichever of the two indices falls in half
    // A takes the first half of the chains.
    const uint64_t idx[2] = {halfOfSample(index) == 0 ? index : index + 1,
                             halfOfSample(index) == 0 ? index + 1 : index};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t p = size_t(y) * w + x;
        for (int hf = 0; hf < 2; ++hf) {
          PathSample s = feature[p];
          s.L = Color(float(half[hf][p * 3] * scale), float(half[hf][p * 3 + 1] * scale),
                      float(half[hf][p * 3 + 2] * scale));
          film.add(x, y, idx[hf], s);
        }
      }
    ++done;
    secondsPerPass = elapsed() - passStart;
  }
  progress.finish();
  stats.seconds = elapsed();
  stats.rays = rays;
  stats.samples = 2 * uint64_t(done) * pixels;
  stats.completedSpp = 2 * done;
  stats.stoppedEarly = stats.stoppedEarly || done < passes;
  stats.rejected = film.rejectedSamples() - rejectedBefore;
  return stats;
}

}  // namespace kiln
