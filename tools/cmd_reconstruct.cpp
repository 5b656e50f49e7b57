// `kiln reconstruct`: a filter over any EXR with DESIGN.md's channel names.
#include <chrono>
#include <cstdio>
#include <memory>

#include "reconstruct/filters/filter_io.h"
#include "render/core/progress.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

struct ReconstructArgs {
  std::string input, output, filter = "auto", errorMap, png;
  std::vector<std::string> params;
  bool quiet = false;
};

void runReconstruct(const ReconstructArgs& a) {
  checkWritable(a.output);
  if (!a.errorMap.empty()) checkWritable(a.errorMap);
  if (!a.png.empty()) checkWritable(a.png);
  FilterInputFile in(a.input);
  Progress bar("reconstruct", 1000, !a.quiet && Progress::stderrIsTerminal());
  double last = 0;
  const FilterResult r = runFilter(in, a.filter, a.params, [&](double f) {
    bar.advance(uint64_t(std::max(0.0, f - last) * 1000));
    last = std::max(last, f);
    return true;
  });
  bar.finish();
  for (const auto& w : r.warnings)
    std::fprintf(stderr, "kiln: warning: %s: %s\n", a.input.c_str(), w.c_str());
  std::map<std::string, std::string> meta = {{"kiln:filter", a.filter},
                                             {"kiln:filterSeconds", std::to_string(r.seconds)}};
  writeFilteredEXR(in, r.color, r.error, a.output, meta);
  if (!a.errorMap.empty()) {
    RenderMetadata md;
    md.strings["kiln:filter"] = a.filter;
    writeImageEXR(r.error.data, r.error.width, r.error.height, {"R", "G", "B"}, a.errorMap, md);
  }
  if (!a.png.empty()) writeRGBPNG(r.color.data, r.color.width, r.color.height, a.png);
  std::printf("kiln reconstruct: %s, %dx%d, %.3f s -> %s\n", a.filter.c_str(), in.width(),
              in.height(), r.seconds, a.output.c_str());
}

}  // namespace

void addReconstructCommand(CLI::App& app) {
  const std::string names = joinNames(filterNames());
  const auto [cmd, args] = addCommand<ReconstructArgs>(
      app, "reconstruct",
      "Filter a noisy render (any EXR with R,G,B and variance.R/G/B; half buffers and "
      "albedo/N/Z features are used where present) into a clean image plus a per-pixel error "
      "estimate (error.R/G/B)");
  addInputAndOutput(cmd, "input", args->input, "Input EXR", args->output,
                    "Output EXR (input's AOVs kept)");
  cmd->add_option("--filter", args->filter,
                  "Filter: " + names +
                      " (default auto: box and nfor blended per pixel by their estimated errors)");
  cmd->add_option("--param", args->params,
                  "Filter parameter key=value (repeatable); every filter takes fireflies=K "
                  "(clamp outliers, 0 = off) and emission_edges=R (smooth a light's partly "
                  "covered edge R pixels along it, 0 = off); `kiln list filters` shows each "
                  "filter's parameters");
  cmd->add_option("--error-map", args->errorMap, "Also write the error estimate as an EXR here");
  cmd->add_option("--png", args->png, "Also write the filtered image as a tone-mapped PNG");
  addQuietFlag(cmd, args->quiet);
  addExrCompressionOption(cmd);
  addAovsOption(cmd);
  cmd->callback([args] { runReconstruct(*args); });
}

}  // namespace kiln::cli
