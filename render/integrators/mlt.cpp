#include "render/integrators/mlt.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>

#include "render/core/error.h"
#include "render/core/hash.h"
#include "render/core/progress.h"
#include "render/integrators/render_loop.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

double unitDouble(uint64_t h) {
  return double(h >> 11) * 0x1p-53;
}

// The primary sample vector of one chain, mutated lazily: a number is only
// brought up to the current iteration when the estimator asks for it
// (Kelemen et al. 2002; the bookkeeping of pbrt-v3's MLTSampler). Its numbers
// are interleaved into kStreams streams, each read in order by its own view.
class PrimarySamples {
 public:
  static constexpr int kStreams = 3;
  // `initial`, if given, supplies the first evaluation's numbers in the order
  // they are asked for (the bootstrap's sampler, at this sample's index), so a
  // chain starting here replays that bootstrap sample; later numbers are the
  // chain's own.
  PrimarySamples(uint64_t seed, uint64_t stream, float largeStep, float sigma,
                 std::shared_ptr<Sampler> initial = nullptr)
      : seed_(seed),
        stream_(stream),
        pLarge_(largeStep),
        sigma_(sigma),
        initial_(std::move(initial)) {}
  PrimarySamples(const PrimarySamples& o)
      : seed_(o.seed_),
        stream_(o.stream_),
        pLarge_(o.pLarge_),
        sigma_(o.sigma_),
        initial_(o.initial_),
        x_(o.x_),
        iteration_(o.iteration_),
        lastLarge_(o.lastLarge_),
        counter_(o.counter_),
        large_(o.large_) {}
  PrimarySamples& operator=(const PrimarySamples&) = delete;

  // A Sampler that reads one stream.
  class View final : public Sampler {
   public:
    View(PrimarySamples& owner, int stream) : Sampler(0, 1), owner_(owner), stream_(stream) {}
    std::unique_ptr<Sampler> clone() const override {
      throw Error("a primary-sample stream cannot be cloned");
    }
    std::string name() const override { return "primary-sample"; }
    float get1D() override {
      const size_t i = size_t(next_++) * kStreams + size_t(stream_);
      return owner_.value(i);
    }
    Vec2 get2D() override {
      const float a = get1D();
      return {a, get1D()};
    }
    void restart() { next_ = 0; }

   private:
    PrimarySamples& owner_;
    int stream_;
    uint32_t next_ = 0;
  };
  View& stream(int k) { return views_[k]; }
  // Every stream back to its first number, for the next evaluation.
  void restart() {
    for (View& v : views_) v.restart();
  }

  void startIteration() {
    initial_.reset();
    ++iteration_;
    large_ = uniform() < pLarge_;
  }
  bool largeStep() const { return large_; }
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
  float value(size_t i) {
    ready(i);
    return float(std::min(x_[i].value, 0x1.fffffep-1));
  }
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
      x.value = initial_ ? double(initial_->get1D()) : uniform();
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
  uint64_t seed_, stream_;
  float pLarge_, sigma_;
  std::shared_ptr<Sampler> initial_;
  std::vector<Value> x_;
  uint64_t iteration_ = 0, lastLarge_ = 0, counter_ = 0;
  bool large_ = true;  // the first evaluation draws every number afresh
  View views_[kStreams] = {View(*this, 0), View(*this, 1), View(*this, 2)};
};

struct State {
  std::vector<PixelSplat> contributions;
  double luminance = 0;
};

// What one state of a chain evaluates: a whole bdpt sample (pssmlt), or
// one strategy of path length `depth` (mmlt).
struct Estimator {
  const Scene& scene;
  BidirectionalIntegrator bdpt;
  PixelFilter box;
  MetropolisIntegrator::Kind kind;
  int maxDepth;  // mmlt: path lengths 1 .. maxDepth segments
  // Per pixel, the weight of a splat's luminance in the target (empty: 1).
  std::vector<float> importance;

  Estimator(const Scene& sc, const MetropolisIntegrator& mlt)
      : scene(sc), kind(mlt.kind), maxDepth(mlt.maxDepth) {
    bdpt.maxDepth = mlt.maxDepth;
    bdpt.rr = mlt.rr;
    box.kind = PixelFilter::Kind::Box;
    box.radius = 0.5f;
  }

  // The state's film position from the camera stream's first numbers,
  // everything it adds to the image, and its total luminance.
  State evaluate(PrimarySamples& x, int depth, uint64_t& rays) const {
    x.restart();
    Sampler& cam = x.stream(0);
    const SampleStreams streams{cam, x.stream(1), x.stream(2)};
    const bool multiplexed = kind == MetropolisIntegrator::Kind::Multiplexed;
    const int n = depth + 1;  // mmlt: the path's vertices, and its strategies
    const int s = multiplexed ? std::min(int(cam.get1D() * float(n)), n - 1) : 0;
    const Vec2 u = cam.get2D();
    const int w = scene.width(), h = scene.height();
    const float fx = u.x * float(w), fy = u.y * float(h);
    const int px = std::min(w - 1, int(fx)), py = std::min(h - 1, int(fy));
    const Ray ray = scene.camera().generateRay(fx, fy);
    const FilmSample film{px, py, fx, fy};
    State st;
    PathSample own;
    if (multiplexed) {
      own = bdpt.sampleStrategy(scene, ray, film, box, s, n - s, streams, st.contributions, rays);
      // One strategy of n chosen uniformly: its weighted value times n.
      own.L *= float(n);
      own.emission *= float(n);
      for (PixelSplat& c : st.contributions) {
        c.L *= float(n);
        c.emission *= float(n);
      }
    } else {
      own = bdpt.sampleWithFilter(scene, ray, film, box, streams, st.contributions, rays);
    }
    st.contributions.push_back({uint32_t(py) * uint32_t(w) + uint32_t(px), own.L, own.emission});
    for (const PixelSplat& c : st.contributions)
      st.luminance +=
          double(luminance(c.L)) * (importance.empty() ? 1.0 : double(importance[c.pixel]));
    return st;
  }

  // Bootstrap sample i's path length: mmlt spreads the samples evenly over
  // the lengths 1 .. maxDepth.
  int depthOf(uint64_t i) const {
    return kind == MetropolisIntegrator::Kind::Multiplexed ? 1 + int(i % uint64_t(maxDepth)) : 0;
  }
  int lengths() const { return kind == MetropolisIntegrator::Kind::Multiplexed ? maxDepth : 1; }
};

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
    if (!sp || !sp->bsdf->isNearSpecular()) break;
    BSDFSample bs;
    if (!scatterByBSDF(never, hit, *sp, sampler, depth, beta, ray, bs)) break;
  }
  return out;
}

// The relative-error importance of each pixel from a bdpt pilot render
// (MetropolisIntegrator::pilotSpp, drawn with the render's sampler): w = 1 /
// sqrt(I^2 + 0.01), I the pilot's luminance over 5 x 5 pixels (one pilot
// pixel is noisy). With target L w a pixel of brightness I gets samples in
// proportion to I w, each splatting b / (N w), so its variance is about
// I b / (N w) and its relMSE term I b / (N w (I^2 + 0.01)); minimising their
// sum at fixed b = sum I w gives w proportional to 1 / sqrt(I^2 + 0.01)
// (Cauchy-Schwarz). Bright pixels get w ~ 1 / I, dark ones at most 10: a
// pixel the pilot missed is still sampled. Within a time limit the pilot
// gets a fifth of it; below 4 spp it is too noisy (a 4-spp pilot once left a
// chain stuck on a streak) and the target stays L (an empty result).
std::vector<float> pilotImportance(const Scene& scene, const MetropolisIntegrator& mlt,
                                   uint64_t seed, const std::string& samplerName,
                                   const RenderOptions& parent, std::atomic<uint64_t>& rays,
                                   int* usedSpp = nullptr) {
  constexpr int kMinSpp = 4;
  BidirectionalIntegrator pilot;
  pilot.maxDepth = mlt.maxDepth;
  pilot.rr = mlt.rr;
  auto sampler = createSampler(samplerName, seed ^ 0x70696c6f74ULL, mlt.pilotSpp);
  const int w = scene.width(), h = scene.height();
  Film film(w, h);
  RenderOptions opt;
  opt.spp = mlt.pilotSpp;
  opt.threads = parent.threads;
  opt.cancel = parent.cancel;
  opt.timeLimit = parent.timeLimit / 5;
  opt.progress = parent.progress;
  const RenderStats st = renderFilm(scene, pilot, *sampler, film, opt);
  rays += st.rays;
  if (st.completedSpp < std::min(kMinSpp, mlt.pilotSpp)) return {};
  if (usedSpp) *usedSpp = st.completedSpp;
  std::vector<double> lum(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const PixelStats s = film.pixel(x, y);
      lum[size_t(y) * w + x] =
          double(luminance(Color(float(s.mean[0]), float(s.mean[1]), float(s.mean[2]))));
    }
  std::vector<float> imp(lum.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0;
      int n = 0;
      for (int v = std::max(0, y - 2); v <= std::min(h - 1, y + 2); ++v)
        for (int u = std::max(0, x - 2); u <= std::min(w - 1, x + 2); ++u, ++n)
          sum += lum[size_t(v) * w + u];
      const double I = sum / n;
      imp[size_t(y) * w + x] = float(1 / std::sqrt(I * I + 0.01));
    }
  return imp;
}

// Per path length (pssmlt: one), the luminance of independent uniform
// samples: b_k is their mean, b the sum of the b_k, and b's variance the sum
// of the b_k's.
struct Tallies {
  std::vector<double> sum, sum2, count;
  explicit Tallies(int lengths)
      : sum(size_t(lengths), 0.0), sum2(size_t(lengths), 0.0), count(size_t(lengths), 0.0) {}
  // The bootstrap's samples, sample i of length i % lengths.
  Tallies(const std::vector<double>& lum, int lengths) : Tallies(lengths) {
    for (size_t i = 0; i < lum.size(); ++i)
      add(int(i % size_t(lengths)), lum[i], lum[i] * lum[i], 1);
  }
  void add(int k, double lum, double lum2, double n) {
    sum[size_t(k)] += lum;
    sum2[size_t(k)] += lum2;
    count[size_t(k)] += n;
  }
  double mean(int k) const { return count[size_t(k)] > 0 ? sum[size_t(k)] / count[size_t(k)] : 0; }
  double b() const {
    double b = 0;
    for (size_t k = 0; k < sum.size(); ++k) b += mean(int(k));
    return b;
  }
  double stdError() const {
    double var = 0;
    for (size_t k = 0; k < sum.size(); ++k) {
      const double n = count[k], m = mean(int(k));
      if (n > 1) var += std::max(0.0, sum2[k] / n - m * m) / (n - 1);
    }
    return std::sqrt(var);
  }
};

// The bootstrap's sampler at sample i (null for `independent`, whose numbers
// the chains' own generator already gives): its samples are those of one
// "pixel" spanning the film, so a stratified or low-discrepancy pattern
// spreads them over the film and the first bounces.
std::shared_ptr<Sampler> bootstrapSampler(const Sampler* pattern, uint64_t i) {
  if (!pattern) return nullptr;
  std::shared_ptr<Sampler> s = pattern->clone();
  s->startSample(0, i);
  return s;
}

// The luminance of `perLength` independent samples of every path length
// (pssmlt: of whole bdpt samples) on the film, sample i from the primary-
// sample stream i (which a chain starting there replays).
std::vector<double> bootstrapLuminance(const Estimator& est, uint64_t seed, int perLength,
                                       float largeStep, float sigma, const Sampler* pattern,
                                       tbb::task_arena& arena, std::atomic<uint64_t>& rays) {
  const int count = perLength * est.lengths();
  std::vector<double> lum(static_cast<size_t>(count));
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, count, 256), [&](const tbb::blocked_range<int>& r) {
          uint64_t localRays = 0;
          for (int i = r.begin(); i != r.end(); ++i) {
            PrimarySamples x(seed, uint64_t(i), largeStep, sigma,
                             bootstrapSampler(pattern, uint64_t(i)));
            lum[size_t(i)] = est.evaluate(x, est.depthOf(uint64_t(i)), localRays).luminance;
          }
          rays += localRays;
        });
  });
  return lum;
}

// The pattern the bootstrap draws from: `sampler`'s kind and seed, built for
// the bootstrap's whole count; null for the independent sampler.
std::unique_ptr<Sampler> bootstrapPattern(const std::string& sampler, uint64_t seed, int count) {
  if (sampler == "independent") return nullptr;
  return createSampler(sampler, seed, count);
}

// Samples per path length for a bootstrap of about `count` in all.
int perLengthOf(const Estimator& est, int count) {
  return std::max(1, count / est.lengths());
}

void checkDepth(const MetropolisIntegrator& mlt) {
  if (mlt.kind != MetropolisIntegrator::Kind::Multiplexed) return;
  if (mlt.maxDepth < 1)
    throw Error(
        "mmlt keeps one population of chains per path length, so it needs a finite "
        "max_depth; set one, e.g. -D max_depth=8 or <integer name=\"max_depth\"> in the "
        "scene's integrator");
  if (size_t(mlt.maxDepth) >= BidirectionalIntegrator::kMaxVertices)
    throw Error("mmlt: max_depth must be below " +
                std::to_string(BidirectionalIntegrator::kMaxVertices) +
                " (bdpt's longest subpath)");
}

// The chains' allocation over the path lengths, fixed by the bootstrap's
// b_k. An mmlt chain never changes its path length, so the lengths get
// chains in proportion to b_k by allocation, not by chance: each half gives
// every length with light at least one chain and the rest by the largest
// b_k per chain (D'Hondt), and a chain's splats carry b_k over its length's
// count. Each half makes about W H / 2 mutations per pass, length k's share
// in proportion to b_k, split evenly over its chains: effort goes where the
// light is, not to the deep lengths that merely hold one chain each.
struct ChainPlan {
  std::vector<int> perHalf;        // chains of each length in one half
  int halfChains = 0;              // chains in one half
  std::vector<uint64_t> perChain;  // mutations per pass of one chain of each length
  uint64_t passMutations = 0;      // mutations of one pass, both halves
};

ChainPlan planChains(const std::vector<double>& bk, int chains, uint64_t pixels) {
  const int K = int(bk.size());
  ChainPlan plan;
  plan.perHalf.assign(size_t(K), 0);
  int lit = 0;
  for (int k = 0; k < K; ++k)
    if (bk[size_t(k)] > 0) plan.perHalf[size_t(k)] = 1, ++lit;
  if (lit == 0) plan.perHalf[0] = 1, lit = 1;
  plan.halfChains = std::max(chains / 2, lit);
  for (int given = lit; given < plan.halfChains; ++given) {
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (bk[size_t(k)] * plan.perHalf[size_t(best)] > bk[size_t(best)] * plan.perHalf[size_t(k)])
        best = k;
    ++plan.perHalf[size_t(best)];
  }
  const double bTotal = std::accumulate(bk.begin(), bk.end(), 0.0);
  plan.perChain.assign(size_t(K), 0);
  for (int k = 0; k < K; ++k) {
    const double share = bTotal > 0 ? bk[size_t(k)] / bTotal : 1.0 / K;
    plan.perChain[size_t(k)] = std::max<uint64_t>(
        1, uint64_t(std::llround(double(pixels) / 2 * share / plan.perHalf[size_t(k)])));
    plan.passMutations += 2 * plan.perChain[size_t(k)] * uint64_t(plan.perHalf[size_t(k)]);
  }
  return plan;
}

struct Chain {
  PrimarySamples x;
  int length;    // index into b_k
  double scale;  // a splat's weight to this half's pass image
  State current;
  std::vector<PixelSplat> splats;                      // this pass's, weighted
  double largeSum = 0, largeSum2 = 0, largeCount = 0;  // this pass's large steps
};

// Each half's chains, each started at a bootstrap sample of its length
// chosen by luminance.
std::vector<Chain> startChains(const ChainPlan& plan, const std::vector<double>& lum, int K,
                               uint64_t seed, float largeStep, float sigma,
                               const Sampler* pattern) {
  std::vector<Chain> chain;
  chain.reserve(size_t(2 * plan.halfChains));
  for (int hf = 0; hf < 2; ++hf)
    for (int k = 0; k < K; ++k) {
      // This length's samples, i = k, k + K, ..., and their luminance CDF.
      std::vector<double> cdf;
      double total = 0;
      for (size_t i = size_t(k); i < lum.size(); i += size_t(K)) cdf.push_back(total += lum[i]);
      for (int j = 0; j < plan.perHalf[size_t(k)]; ++j) {
        const uint64_t c = chain.size();
        size_t pick = 0;
        if (total > 0) {
          const double u = unitDouble(hash4(seed, c, 0x5354415254ULL, 0)) * total;
          pick = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
          pick = std::min(pick, cdf.size() - 1);
        }
        const uint64_t idx = uint64_t(k) + uint64_t(pick) * uint64_t(K);
        chain.push_back(
            {PrimarySamples(seed, idx, largeStep, sigma, bootstrapSampler(pattern, idx)),
             k,
             0.0,
             State{},
             {}});
      }
    }
  return chain;
}

// One chain's mutations of a pass, each splatting the expected values: the
// current state with 1 - a, the proposal with a. Returns early when asked
// to stop.
template <class ShouldStop>
bool mutateChain(Chain& ch, const Estimator& est, uint64_t mutations, const ShouldStop& shouldStop,
                 uint64_t& rays) {
  ch.splats.clear();
  for (uint64_t m = 0; m < mutations; ++m) {
    if ((m & 255) == 0 && shouldStop()) return false;
    ch.x.startIteration();
    State proposed = est.evaluate(ch.x, est.depthOf(uint64_t(ch.length)), rays);
    if (ch.x.largeStep()) {
      ch.largeSum += proposed.luminance;
      ch.largeSum2 += proposed.luminance * proposed.luminance;
      ++ch.largeCount;
    }
    const double a =
        ch.current.luminance > 0 ? std::min(1.0, proposed.luminance / ch.current.luminance) : 1.0;
    if (ch.current.luminance > 0 && a < 1)
      for (const PixelSplat& s : ch.current.contributions) {
        const float f = float((1 - a) / ch.current.luminance);
        ch.splats.push_back({s.pixel, s.L * f, s.emission * f});
      }
    if (proposed.luminance > 0 && a > 0)
      for (const PixelSplat& s : proposed.contributions) {
        const float f = float(a / proposed.luminance);
        ch.splats.push_back({s.pixel, s.L * f, s.emission * f});
      }
    if (ch.x.uniform() < a) {
      ch.x.accept();
      ch.current = std::move(proposed);
    } else {
      ch.x.reject();
    }
  }
  return true;
}

// A pass's two film samples per pixel: each half's chains' splats, with the
// pass's features. Whichever of the two indices falls in half A takes the
// first half of the chains.
void addPass(const std::vector<Chain>& chain, int halfChains,
             const std::vector<PathSample>& feature, uint64_t index, std::vector<double> (&half)[2],
             Film& film) {
  const int w = film.width(), h = film.height();
  for (auto& buf : half) std::fill(buf.begin(), buf.end(), 0.0);
  for (size_t c = 0; c < chain.size(); ++c)
    for (const PixelSplat& s : chain[c].splats) {
      double* h6 = &half[int(c) < halfChains ? 0 : 1][s.pixel * 6];
      for (int k = 0; k < 3; ++k) {
        h6[k] += double(s.L[k]) * chain[c].scale;
        h6[3 + k] += double(s.emission[k]) * chain[c].scale;
      }
    }
  const uint64_t idx[2] = {halfOfSample(index) == 0 ? index : index + 1,
                           halfOfSample(index) == 0 ? index + 1 : index};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      for (int hf = 0; hf < 2; ++hf) {
        const double* h6 = &half[hf][p * 6];
        PathSample s = feature[p];
        s.L = Color(float(h6[0]), float(h6[1]), float(h6[2]));
        s.emission = Color(float(h6[3]), float(h6[4]), float(h6[5]));
        film.add(x, y, idx[hf], s);
      }
    }
}

// What render() refuses: a sample map, an odd or too small chain count, a
// film whose pixels differ in sample count or hold an odd count. Returns the
// film's count.
uint64_t checkRender(const MetropolisIntegrator& mlt, const Film& film, const RenderOptions& opt) {
  const std::string name = mlt.name();
  if (opt.samplesPerPixel)
    throw Error(name +
                " renders whole-image passes; it cannot follow a sample map (adaptive "
                "sampling); use --integrator path");
  if (mlt.chains < 2 || mlt.chains % 2)
    throw Error(name + ": chains must be an even number, at least 2");
  checkDepth(mlt);
  const uint64_t first = film.taken(0, 0);
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x)
      if (film.taken(x, y) != first)
        throw Error(name + " needs every pixel at the same sample count");
  if (first % 2)
    throw Error(name +
                " adds two samples per pass (one per half of its chains); the film holds "
                "an odd count");
  return first;
}

}  // namespace

double MetropolisIntegrator::bootstrap(const Scene& scene, uint64_t seed, int count,
                                       double* stdError, int threads,
                                       const std::string& sampler) const {
  checkDepth(*this);
  Estimator est(scene, *this);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  std::atomic<uint64_t> rays{0};
  if (pilotSpp > 0) {
    RenderOptions opt;
    opt.threads = threads;
    est.importance = pilotImportance(scene, *this, seed, sampler, opt, rays);
  }
  const int m = perLengthOf(est, count);
  const auto pattern = bootstrapPattern(sampler, seed, m * est.lengths());
  const std::vector<double> lum =
      bootstrapLuminance(est, seed, m, largeStep, sigma, pattern.get(), arena, rays);
  const int K = est.lengths();
  const Tallies tally(lum, K);
  if (stdError) *stdError = tally.stdError();
  return tally.b();
}

namespace {

// One render's chains, from the bootstrap to the last pass.
class MetropolisRun {
 public:
  MetropolisRun(const Scene& scene, const MetropolisIntegrator& mlt, const Sampler& kind,
                Film& film, const RenderOptions& opt)
      : scene_(scene),
        mlt_(mlt),
        seed_(kind.seed()),
        sampler_(kind.name()),
        film_(film),
        opt_(opt),
        loop_(opt, film),
        est_(scene, mlt),
        pixels_(uint64_t(film.width()) * film.height()),
        tally_(1) {}

  // The pilot's importance first: the bootstrap's b and starts are of L w.
  // Then the bootstrap: b_k per path length k (pssmlt: one b for all), and
  // each chain's start chosen by luminance among its length's samples.
  void bootstrap() {
    if (mlt_.pilotSpp > 0)
      est_.importance = pilotImportance(scene_, mlt_, seed_, sampler_, opt_, loop_.rays,
                                        &loop_.stats.mltPilotSpp);
    const uint64_t least = MetropolisIntegrator::kMinBootstrapPerLength * uint64_t(est_.lengths());
    const int nBoot = mlt_.bootstrapSamples > 0
                          ? mlt_.bootstrapSamples
                          : int(std::clamp<uint64_t>(pixels_, least, 1 << 24));
    const int perLength = perLengthOf(est_, nBoot), K = est_.lengths();
    pattern_ = bootstrapPattern(sampler_, seed_, perLength * K);
    const std::vector<double> lum =
        bootstrapLuminance(est_, seed_, perLength, mlt_.largeStep, mlt_.sigma, pattern_.get(),
                           loop_.arena(), loop_.rays);
    // Each length's luminance sums and counts: the bootstrap's, then every
    // large step's proposal (an independent uniform sample too, Kelemen et
    // al. 2002 sec. 5), so b_k keeps improving and its bias vanishes as the
    // render goes on. Pass p is scaled by the b_k known before it.
    tally_ = Tallies(lum, K);
    std::vector<double> bk(static_cast<size_t>(K));
    for (int k = 0; k < K; ++k) bk[size_t(k)] = tally_.mean(k);
    plan_ = planChains(bk, mlt_.chains, pixels_);
    chain_ = startChains(plan_, lum, K, seed_, mlt_.largeStep, mlt_.sigma, pattern_.get());
    loop_.arena().execute([&] {
      tbb::parallel_for(size_t(0), chain_.size(), [&](size_t c) {
        uint64_t localRays = 0;
        Chain& ch = chain_[c];
        ch.current = est_.evaluate(ch.x, est_.depthOf(uint64_t(ch.length)), localRays);
        loop_.rays += localRays;
      });
    });
  }

  // Passes of two film samples each from the film's count `first` on, until
  // the spp, the time limit or a cancel; a cut pass is dropped whole.
  RenderStats runPasses(uint64_t first) {
    const int passes = (std::max(opt_.spp, 1) + 1) / 2;
    loop_.startProgress(uint64_t(passes) * plan_.passMutations);
    half_[0].assign(pixels_ * 6, 0.0);
    half_[1].assign(pixels_ * 6, 0.0);
    feature_.assign(pixels_, PathSample{});
    featureSampler_ = createSampler("independent", seed_ ^ 0x66656174ULL, 1);
    int done = 0;
    double secondsPerPass = 0, passB = 0;
    while (done < passes && !loop_.shouldStop()) {
      if (loop_.wouldOverrun(secondsPerPass, done > 0)) break;
      const double passStart = loop_.elapsed();
      const double b = tally_.b();  // what this pass is scaled by
      if (!runPass(first + 2 * uint64_t(done))) break;
      passB += b;
      ++done;
      secondsPerPass = loop_.elapsed() - passStart;
    }
    RenderStats stats = loop_.finish(film_, 2 * uint64_t(done) * pixels_, 2 * done, 2 * passes);
    stats.mltPassNormalisation = done > 0 ? passB / done : 0;
    stats.mltNormalisation = tally_.b();
    stats.mltNormalisationError = tally_.stdError();
    return stats;
  }

 private:
  // Every chain's mutations and the features for film sample `index` (and
  // index + 1); false when the pass was cut.
  bool runPass(uint64_t index) {
    // W H b_k over the length's mutations in a half.
    for (Chain& ch : chain_)
      ch.scale =
          double(pixels_) * tally_.mean(ch.length) /
          double(plan_.perChain[size_t(ch.length)] * uint64_t(plan_.perHalf[size_t(ch.length)]));
    loop_.arena().execute([&] {
      tbb::parallel_for(size_t(0), chain_.size(), [&](size_t c) {
        uint64_t localRays = 0;
        const uint64_t mutations = plan_.perChain[size_t(chain_[c].length)];
        if (!mutateChain(
                chain_[c], est_, mutations, [this] { return loop_.shouldStop(); }, localRays))
          return;
        loop_.rays += localRays;
        loop_.advance(mutations);
      });
      renderFeatures(index);
    });
    if (loop_.stopped()) return false;
    addPass(chain_, plan_.halfChains, feature_, index, half_, film_);
    for (Chain& ch : chain_) {
      tally_.add(ch.length, ch.largeSum, ch.largeSum2, ch.largeCount);
      ch.largeSum = ch.largeSum2 = ch.largeCount = 0;
    }
    return true;
  }

  // The features, one jittered first hit per pixel and pass.
  void renderFeatures(uint64_t index) {
    const int w = film_.width();
    tbb::parallel_for(0, film_.height(), [&](int y) {
      auto smp = featureSampler_->clone();
      uint64_t localRays = 0;
      for (int x = 0; x < w; ++x) {
        const uint32_t p = uint32_t(y) * uint32_t(w) + uint32_t(x);
        smp->startSample(p, index);
        feature_[p] = features(scene_, x, y, *smp, localRays);
      }
      loop_.rays += localRays;
    });
  }

  const Scene& scene_;
  const MetropolisIntegrator& mlt_;
  const uint64_t seed_;
  const std::string sampler_;
  Film& film_;
  const RenderOptions& opt_;
  RenderLoop loop_;
  Estimator est_;
  const uint64_t pixels_;
  std::unique_ptr<Sampler> pattern_;
  Tallies tally_;
  ChainPlan plan_;
  std::vector<Chain> chain_;
  std::vector<double> half_[2];
  std::vector<PathSample> feature_;
  std::unique_ptr<Sampler> featureSampler_;
};

}  // namespace

RenderStats MetropolisIntegrator::render(const Scene& scene, const Sampler& bootstrapKind,
                                         Film& film, const RenderOptions& opt) const {
  const uint64_t first = checkRender(*this, film, opt);
  MetropolisRun run(scene, *this, bootstrapKind, film, opt);
  run.bootstrap();
  return run.runPasses(first);
}

std::unique_ptr<Integrator> createMetropolisIntegrator(MetropolisIntegrator::Kind kind,
                                                       const PluginNode& node) {
  auto m = std::make_unique<MetropolisIntegrator>(kind);
  // The defaults are the members' own.
  m->bootstrapSamples = node.getInt("bootstrap", m->bootstrapSamples);
  m->chains = node.getInt("chains", m->chains);
  m->largeStep = node.getFloat("large_step", m->largeStep);
  m->sigma = node.getFloat("sigma", m->sigma);
  m->pilotSpp = node.getInt("pilot", m->pilotSpp);
  if (m->bootstrapSamples < 0 || m->chains < 2 || m->chains % 2 || !(m->largeStep >= 0) ||
      !(m->largeStep <= 1) || !(m->sigma > 0) || m->pilotSpp < 0 || m->pilotSpp > 4096)
    throw Error(node.file, node.line,
                m->name() +
                    " needs bootstrap >= 0, an even chains >= 2, large_step in [0, 1], "
                    "sigma > 0 and pilot in [0, 4096]");
  return m;
}

}  // namespace kiln
