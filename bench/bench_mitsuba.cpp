// `kiln bench mitsuba`: Mitsuba 3's own render tests (mitsuba-data's
// tests/scenes), judged by Mitsuba's own acceptance rule
// (src/render/tests/test_renders.py). Each scene is rendered by Kiln at
// 2e6 samples in all (seed 0), with the integrator its file name ends in;
// every pixel's channel gets a two-sided z-test against the RGB reference,
// whose variance image holds the per-sample variance (the moment
// integrator's second moment less the squared mean), floored at 1e-4. A
// scene passes when at least 99.75% of the values keep p above the Sidak
// level of 0.01 over the pixels. As Mitsuba, both images are compared in XYZ.
// That rule takes the renderer under test to be as noisy as the reference's;
// the same rule with Kiln's own per-sample variance in the z-test tells a
// noisier estimator from a biased one, and the median ratio of the two
// variances says how much noisier.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench/bench.h"
#include "render/core/error.h"
#include "render/integrators/renderer.h"
#include "render/io/image_io.h"

namespace kiln::cli {

namespace {

namespace fs = std::filesystem;

// Linear sRGB to CIE XYZ (D65), as Mitsuba's Bitmap::convert applies it.
Vec3 toXYZ(float r, float g, float b) {
  return {0.412453f * r + 0.357580f * g + 0.180423f * b,
          0.212671f * r + 0.715160f * g + 0.072169f * b,
          0.019334f * r + 0.119193f * g + 0.950227f * b};
}

struct Verdict {
  double passing = 0, minP = 1, meanRatio = 0, ownPassing = 0, varianceRatio = 0;
  bool accepted = false, ownAccepted = false;
};

// `kilnVar`: Kiln's per-sample variance (its variance of the mean times spp).
Verdict mitsubaZTest(const RGBImage& kiln, const RGBImage& kilnVar, const RGBImage& ref,
                     const RGBImage& refVar, int spp) {
  const size_t pixels = size_t(ref.width) * ref.height;
  const double alpha = 1 - std::pow(1 - 0.01, 1.0 / double(pixels));
  size_t pass = 0, ownPass = 0;
  double sumK = 0, sumR = 0;
  std::vector<double> ratios;
  Verdict v;
  const auto pValue = [&](double diff, double var) {
    return std::erfc(std::abs(diff) * std::sqrt(spp / std::max(var, 1e-4)) / std::sqrt(2.0));
  };
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      const Vec3 k = toXYZ(kiln.at(x, y, 0), kiln.at(x, y, 1), kiln.at(x, y, 2));
      const Vec3 kv = toXYZ(kilnVar.at(x, y, 0), kilnVar.at(x, y, 1), kilnVar.at(x, y, 2));
      const Vec3 r = toXYZ(ref.at(x, y, 0), ref.at(x, y, 1), ref.at(x, y, 2));
      const Vec3 s = toXYZ(refVar.at(x, y, 0), refVar.at(x, y, 1), refVar.at(x, y, 2));
      for (int c = 0; c < 3; ++c) {
        const double diff = double(k[c]) - r[c], p = pValue(diff, s[c]);
        pass += p > alpha;
        ownPass += pValue(diff, kv[c]) > alpha;
        v.minP = std::min(v.minP, p);
        sumK += k[c];
        sumR += r[c];
        if (s[c] > 1e-4) ratios.push_back(double(kv[c]) / s[c]);
      }
    }
  v.passing = double(pass) / double(3 * pixels);
  v.accepted = double(pass) / 3 >= 0.9975 * double(pixels);
  v.ownPassing = double(ownPass) / double(3 * pixels);
  v.ownAccepted = double(ownPass) / 3 >= 0.9975 * double(pixels);
  v.meanRatio = sumR > 0 ? sumK / sumR : 0;
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    v.varianceRatio = ratios[ratios.size() / 2];
  }
  return v;
}

RGBImage perSampleVariance(const Film& film, int spp) {
  RGBImage img = filmMean(film);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const PixelStats p = film.pixel(x, y);
      for (int c = 0; c < 3; ++c)
        img.rgb[(size_t(y) * img.width + x) * 3 + c] = float(p.varianceOfMean(c) * spp);
    }
  return img;
}

// Mitsuba's integrator names that Kiln renders under another of its own.
std::string kilnIntegrator(const std::string& suffix, std::string& note) {
  if (suffix == "ptracer") {
    note = "ptracer rendered by bdpt";
    return "bdpt";
  }
  return suffix;
}

// The message's first line, its paths relative to `root`.
std::string firstLine(std::string s, const std::string& root) {
  const size_t nl = s.find('\n');
  if (nl != std::string::npos) s.resize(nl);
  std::string prefix = fs::path(root).lexically_normal().string();
  if (prefix.empty() || prefix.back() != '/') prefix += '/';
  for (size_t at; (at = s.find(prefix)) != std::string::npos;) s.erase(at, prefix.size());
  return s;
}

std::string format(const char* fmt, double v) {
  char text[32];
  std::snprintf(text, sizeof text, fmt, v);
  return text;
}

// scene, then Mitsuba's verdict and its figures, then the verdict with
// Kiln's own variance, the variance ratio, seconds and a note.
void printRow(const std::array<std::string, 11>& c) {
  std::printf("%-58s %-7s %5s %9s %8s %9s %-7s %9s %7s %6s  %s\n", c[0].c_str(), c[1].c_str(),
              c[2].c_str(), c[3].c_str(), c[4].c_str(), c[5].c_str(), c[6].c_str(), c[7].c_str(),
              c[8].c_str(), c[9].c_str(), c[10].c_str());
}

}  // namespace

void runBenchMitsuba(const BenchMitsubaArgs& a) {
  std::vector<fs::path> scenes;
  for (const auto& dir : fs::directory_iterator(a.scenes)) {
    if (!dir.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(dir.path()))
      if (f.path().extension() == ".xml") scenes.push_back(f.path());
  }
  std::sort(scenes.begin(), scenes.end());
  if (scenes.empty())
    throw Error(a.scenes + ": no scenes in its folders (give mitsuba-data's tests/scenes)");
  std::printf(
      "Mitsuba 3's render tests under %s, rendered by Kiln at %lld samples a scene (seed %llu), "
      "judged by Mitsuba's rule: >= 99.75%% of pixel values pass a z-test at Sidak(0.01)\n\n",
      a.scenes.c_str(), (long long)a.budget, (unsigned long long)a.seed);
  printRow({"scene", "verdict", "spp", "passing", "min p", "mean K/M", "own-var", "passing",
            "var K/M", "s", "note"});
  int rendered = 0, accepted = 0, ownAccepted = 0, withReference = 0;
  for (const fs::path& file : scenes) {
    const std::string name = fs::relative(file, a.scenes).string();
    const std::string stem = file.stem().string();
    const size_t cut = stem.rfind('_');
    const std::string suffix = cut == std::string::npos ? "" : stem.substr(cut + 1);
    const fs::path refDir = file.parent_path() / "refs";
    const fs::path ref = refDir / (stem.substr(0, cut) + "_ref_rgb.exr");
    const fs::path var = refDir / (stem.substr(0, cut) + "_ref_rgb_var.exr");
    if (!fs::exists(ref) || !fs::exists(var)) {
      printRow({name, "-", "", "", "", "", "", "", "", "", "no RGB reference and variance"});
      continue;
    }
    ++withReference;
    std::string note;
    const std::string integrator = kilnIntegrator(suffix, note);
    try {
      SceneOverrides ov;
      ov.integrator = integrator;
      const auto t0 = std::chrono::steady_clock::now();
      auto scene = Scene::load(file.string(), ov);
      const RGBImage r = rgbOf(readImage(ref.string()), ref.string()),
                     rv = rgbOf(readImage(var.string()), var.string());
      if (r.width != scene->width() || r.height != scene->height() || rv.width != r.width ||
          rv.height != r.height)
        throw Error(ref.string() + ": its size is not the scene's film");
      const int spp =
          std::max(1, int(a.budget / (int64_t(scene->width()) * int64_t(scene->height()))));
      const Film film =
          renderWith(*scene, scene->integratorType(), scene->samplerName(), spp, a.seed, a.threads);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const Verdict v = mitsubaZTest(filmMean(film), perSampleVariance(film, spp), r, rv, spp);
      ++rendered;
      accepted += v.accepted;
      ownAccepted += v.ownAccepted;
      printRow({name, v.accepted ? "pass" : "FAIL", std::to_string(spp),
                format("%.3f%%", 100 * v.passing), format("%.1e", v.minP),
                format("%.4f", v.meanRatio), v.ownAccepted ? "pass" : "FAIL",
                format("%.3f%%", 100 * v.ownPassing), format("%.2f", v.varianceRatio),
                format("%.1f", secs), note});
    } catch (const Error& e) {
      printRow({name, "refused", "", "", "", "", "", "", "", "", firstLine(e.what(), a.scenes)});
    }
    std::fflush(stdout);
  }
  std::printf(
      "\n%d of %zu scenes have an RGB reference; Kiln renders %d of them, %d pass (%d with "
      "Kiln's own variance in the z-test)\n",
      withReference, scenes.size(), rendered, accepted, ownAccepted);
}

}  // namespace kiln::cli
