// `kiln merge`: combines the films of a render's shards (kiln render --shard,
// --samples-from, or earlier merges) into the film of one render with all
// their samples. Each part's exact state (PART.exr.kfilm) is read, so the sums
// add as integers and the result is bitwise the single render's.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "pipeline/film_state.h"
#include "pipeline/version.h"
#include "render/core/error.h"
#include "render/io/image_io.h"
#include "render/scene/scene_sources.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

struct MergeArgs {
  std::vector<std::string> parts;
  std::string output, png;
  double exposure = 0;
};

// Every part must come from the same render: the same scene, parameters,
// sampler, seed, sample pattern, integrator and depth.
void checkSameRender(const CheckpointInfo& a, const CheckpointInfo& b, const std::string& pa,
                     const std::string& pb) {
  auto differ = [&](const std::string& what, const std::string& va, const std::string& vb) {
    if (va != vb)
      throw Error(pb, 0,
                  "was rendered with " + what + " " + vb + " but " + pa + " with " + va +
                      "; merge only shards of one render (the same scene, -D parameters, "
                      "--spp, --seed, --sampler and --integrator)");
  };
  differ("seed", std::to_string(a.seed), std::to_string(b.seed));
  differ("sampler", a.sampler, b.sampler);
  differ("a sample pattern of spp", std::to_string(a.patternSpp), std::to_string(b.patternSpp));
  differ("integrator", a.integrator, b.integrator);
  differ("max_depth", std::to_string(a.maxDepth), std::to_string(b.maxDepth));
  if (a.sceneIdentity != b.sceneIdentity)
    throw Error(pb, 0,
                "was rendered from another scene file, other -D parameters or another "
                "resolution than " +
                    pa + " (the scene identity differs); merge only shards of one render");
}

// Shards rendered from other contents of the scene's files are named by the
// file that differs (their kiln:sources); the identity check below catches
// the rest.
void checkSameSources(const Image& a, const Image& b, const std::string& pa,
                      const std::string& pb) {
  auto ia = a.metadata.find("kiln:sources"), ib = b.metadata.find("kiln:sources");
  if (ia == a.metadata.end() || ib == b.metadata.end()) return;
  const std::string changed = sourcesChanged(parseManifest(ia->second), parseManifest(ib->second));
  if (!changed.empty())
    throw Error(pb, 0,
                "was rendered from other contents of the scene than " + pa + ": " + changed +
                    "; merge only shards of one render");
}

double number(const Image& img, const std::string& key, double fallback) {
  auto it = img.metadata.find("kiln:" + key);
  if (it == img.metadata.end()) return fallback;
  try {
    return std::stod(it->second);
  } catch (const std::logic_error&) {
    return fallback;
  }
}

// The merged film's metadata: the first part's, with the counts and times of
// the whole.
RenderMetadata mergedMetadata(const std::vector<Image>& images, const CheckpointInfo& first,
                              const Film& merged) {
  RenderMetadata meta;
  for (const auto& [k, v] : images[0].metadata)
    if (k.rfind("kiln:", 0) == 0) meta.strings[k] = v;
  for (const char* k :
       {"kiln:spp", "kiln:seconds", "kiln:rejectedSamples", "kiln:part", "kiln:samplesFrom",
        "kiln:samplesTo", "kiln:state", "kiln:samplerSpp", "kiln:maxDepth"})
    meta.strings.erase(k);
  double seconds = 0, from = 1e300, to = 0;
  bool uniform = true;
  for (const Image& img : images) {
    seconds += number(img, "seconds", 0);
    const double f = number(img, "samplesFrom", -1), t = number(img, "samplesTo", -1);
    uniform = uniform && f >= 0 && t >= 0;
    from = std::min(from, f);
    to = std::max(to, t);
  }
  meta.numbers["spp"] = double(merged.takenSamples()) / (double(merged.width()) * merged.height());
  meta.numbers["seconds"] = seconds;  // summed over the parts: the farm's render time
  meta.numbers["rejectedSamples"] = double(merged.rejectedSamples());
  meta.numbers["samplerSpp"] = first.patternSpp;
  meta.numbers["maxDepth"] = first.maxDepth;
  meta.numbers["mergedParts"] = double(images.size());
  meta.strings["version"] = KILN_VERSION;
  if (uniform) {
    meta.numbers["samplesFrom"] = from;
    meta.numbers["samplesTo"] = to;
  }
  return meta;
}

// A part's channels that are not the film's statistics (the cache's debug
// AOVs, an adaptive render's error), and no pixels of the rest: the film
// comes from the part's exact state.
Image channelsBesideTheFilm(Image img) {
  Image out;
  out.width = img.width;
  out.height = img.height;
  out.metadata = std::move(img.metadata);
  std::vector<int> keep;
  for (size_t c = 0; c < img.channels.size(); ++c)
    if (!isFilmChannel(img.channels[c])) {
      keep.push_back(int(c));
      out.channels.push_back(img.channels[c]);
    }
  out.data.reserve(size_t(img.width) * img.height * keep.size());
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i)
    for (int c : keep) out.data.push_back(img.data[i * img.channels.size() + size_t(c)]);
  return out;
}

// Those channels come from a deterministic pass every shard repeats; they are
// kept when all agree.
struct KeptChannel {
  std::vector<std::string> names;  // one: ExtraChannels takes a list
  std::vector<float> values;
};
std::vector<KeptChannel> agreeingChannels(const std::vector<Image>& images) {
  std::vector<KeptChannel> kept;
  const Image& first = images[0];
  for (size_t c = 0; c < first.channels.size(); ++c) {
    const std::string& name = first.channels[c];
    KeptChannel k{{name}, {}};
    bool same = true;
    for (int y = 0; y < first.height && same; ++y)
      for (int x = 0; x < first.width && same; ++x) {
        const float v = first.at(x, y, int(c));
        k.values.push_back(v);
        for (size_t i = 1; i < images.size() && same; ++i) {
          const int ci = images[i].channel(name);
          same = ci >= 0 && images[i].at(x, y, ci) == v;
        }
      }
    if (same)
      kept.push_back(std::move(k));
    else
      std::fprintf(stderr, "kiln: warning: channel %s differs between the parts; left out\n",
                   name.c_str());
  }
  return kept;
}

void runMerge(const MergeArgs& a) {
  checkWritable(a.output);
  if (!a.png.empty()) checkWritable(a.png);
  for (size_t i = 0; i < a.parts.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (a.parts[i] == a.parts[j])
        throw Error(a.parts[i] + " is given twice; merge each shard once");
  // One part's film at a time beside the merged one.
  std::vector<Image> images;
  std::vector<CheckpointInfo> infos;
  FilmMerger merger;
  for (const std::string& p : a.parts) {
    Image img = readImage(p);
    LoadedFilm film = loadFilm(img, p, true);
    images.push_back(channelsBesideTheFilm(std::move(img)));
    checkSameSources(images[0], images.back(), a.parts[0], p);
    checkSameRender(infos.empty() ? film.info : infos[0], film.info, a.parts[0], p);
    infos.push_back(film.info);
    merger.add(film.film, p);
  }
  const Film merged = merger.finish();
  RenderMetadata meta = mergedMetadata(images, infos[0], merged);
  CheckpointInfo info = infos[0];
  info.part = "merged";
  for (const CheckpointInfo& i : infos) info.targetSpp = std::max(info.targetSpp, i.targetSpp);
  writeFilmState(merged, info, a.output, meta);
  const std::vector<KeptChannel> kept = agreeingChannels(images);
  std::vector<ExtraChannels> extra;
  for (const KeptChannel& k : kept) extra.push_back({k.names, k.values});
  writeFilmEXR(merged, a.output, meta, extra);
  if (!a.png.empty()) writeFilmPNG(merged, a.png, float(a.exposure));
  std::printf("kiln merge: %zu parts, %dx%d, %.4g spp, %llu NaN/Inf samples dropped -> %s\n",
              a.parts.size(), merged.width(), merged.height(), meta.numbers["spp"],
              (unsigned long long)merged.rejectedSamples(), a.output.c_str());
}

}  // namespace

void addMergeCommand(CLI::App& app) {
  const auto [cmd, args] = addCommand<MergeArgs>(
      app, "merge",
      "Combine the films of a render's shards (kiln render --shard I/N or --samples-from A "
      "--samples-to B, or earlier merges) into the film of one render with all their samples: "
      "bitwise the same image. Each PART.exr needs its PART.exr.kfilm beside it; the output "
      "gets one too, so merges can be merged and continued.");
  addInputAndOutput(cmd, "parts", args->parts, "The shards' EXRs, in any order", args->output,
                    "Merged EXR path");
  cmd->add_option("--png", args->png, "Also write a tone-mapped sRGB PNG here");
  cmd->add_option("--exposure", args->exposure, "Exposure in stops for --png (default 0)");
  addExrCompressionOption(cmd);
  addAovsOption(cmd);
  cmd->callback([args] { runMerge(*args); });
}

}  // namespace kiln::cli
