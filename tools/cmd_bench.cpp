// `kiln bench`: benchmarks that print figures (run by hand, not asserted).
#include <cstdlib>
#include <memory>

#include "bench/bench.h"
#include "render/samplers/sampler.h"
#include "tools/bench_record.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

// A bench of one scene against its reference: the scene and -D, the
// reference and the spp it is rendered at when there is none, threads.
void addBenchSceneOptions(CLI::App* cmd, BenchSceneArgs& a) {
  addSceneOptions(cmd, a.scene, a.defines);
  cmd->add_option("--reference", a.reference,
                  "Reference EXR, box-downsampled when larger (default: TungstenRender.exr "
                  "beside the scene, else rendered at --reference-spp and written here)");
  cmd->add_option("--reference-spp", a.referenceSpp, "Reference spp (default 4096)")
      ->check(CLI::Range(64, 1 << 24));
  addThreadsOption(cmd, a.threads);
}

void addBenchRays(CLI::App* bench) {
  const auto [rays, args] = addCommand<BenchRaysArgs>(
      *bench, "rays",
      "Raw Embree throughput for incoherent rays in the scene's bounds, against the path "
      "integrator's rays/s and samples/s on the same scene, measured in one run");
  addSceneOptions(rays, args->scene, args->defines);
  addThreadsOption(rays, args->threads);
  addSppOption(rays, args->spp, "Samples per pixel for the integrator run (default 16)");
  rays->add_option("--rays", args->rays, "Incoherent rays for the raw run (default 4194304)")
      ->check(CLI::Range(int64_t(4096), int64_t(1) << 30));
  rays->callback(recorded(rays, [args] { runBenchRays(*args); }));
}

void addBenchSpeed(CLI::App* bench) {
  const auto [spd, args] = addCommand<BenchSpeedArgs>(
      *bench, "speed",
      "What a user waits for, as whole kiln processes: start-up (--help, a 64x64 render), each "
      "sampler's seconds and relMSE at --spp and its efficiency 1/(relMSE*s) beside Blender's "
      "Cycles on the same scene at the same samples (its render call timed), and a --side "
      "square render at 1 spp: process against render time, bytes per pixel, and reconstruct's "
      "process against its filtering");
  addBenchSceneOptions(spd, *args);
  addSppOption(spd, args->spp, "Samples per pixel of the sampler runs (default 64)");
  spd->add_option("--side", args->side, "Side of the large render (default 2048)")
      ->check(CLI::Range(128, 8192));
  spd->add_option("--repeats", args->repeats,
                  "Runs per start-up and large-render figure, their median (default 5)")
      ->check(CLI::Range(1, 100));
  spd->add_option("--folder", args->folder,
                  "Where the runs' files go, removed after (default out)");
  spd->add_option("--blender", args->blender,
                  "Blender binary whose Cycles renders the scene for comparison (default blender, "
                  "found on PATH; Debian: apt-get install blender); none skips it. Cycles reads "
                  "rectangles, cubes, OBJ meshes, diffuse BSDFs and area lights: other scenes "
                  "print why it did not run");
  spd->callback(recorded(spd, [args] { runBenchSpeed(*args); }));
}

void addBenchSamplers(CLI::App* bench) {
  const auto [smp, sargs] = addCommand<BenchSamplersArgs>(
      *bench, "samplers",
      "The lecture's sampling-pattern study: independent, stratified, lhs and sobol on a soft "
      "shadow (direct light), relMSE at 64 spp and convergence slopes from 4 to 4096 spp against "
      "a ground truth; writes PREFIX-strip.png and PREFIX-convergence.svg");
  addSceneOptions(smp, sargs->scene, sargs->defines, false,
                  "Scene (default: data/soft-shadow.xml)");
  smp->add_option("--reference-spp", sargs->referenceSpp,
                  "Ground-truth samples per pixel (default 65536)")
      ->check(CLI::Range(4096, 1 << 24));
  addThreadsOption(smp, sargs->threads);
  smp->add_option("-o,--output", sargs->outputPrefix,
                  "Prefix of the PNG and SVG written (default out/samplers)");
  smp->callback(recorded(smp, [sargs] {
    if (sargs->scene.empty()) sargs->scene = std::string(KILN_DATA_DIR) + "/soft-shadow.xml";
    runBenchSamplers(*sargs);
  }));
}

void addBenchFilters(CLI::App* bench) {
  const auto [flt, fargs] = addCommand<BenchFiltersArgs>(
      *bench, "filters",
      "Every reconstruction filter on the scene's render at --spp (box pixel filter) against a "
      "reference: relMSE, seconds (with and without the error estimate), seconds per "
      "megapixel; Open Image Denoise beside them where its network is given");
  addBenchSceneOptions(flt, *fargs);
  addSppOption(flt, fargs->spp, "Input samples per pixel (default 16)");
  flt->add_option("--seeds", fargs->seeds,
                  "Inputs rendered with seeds 1..N; each filter's relMSE is given as their "
                  "mean, min and max, its seconds as the mean (default 4)")
      ->check(CLI::Range(1, 1000));
  const std::string samplers = joinNames(samplerNames());
  flt->add_option("--sampler", fargs->sampler,
                  "Sample pattern of the inputs: " + samplers + " (default independent)")
      ->check(CLI::IsMember(samplerNames()));
  if (const char* e = std::getenv("OIDN_TRAINING")) fargs->oidnTraining = e;
  if (const char* e = std::getenv("OIDN_WEIGHTS")) fargs->oidnWeights = e;
  flt->add_option("--oidn-training", fargs->oidnTraining,
                  "Open Image Denoise 1.4.3's training/ folder (default $OIDN_TRAINING): with "
                  "--oidn-weights, OIDN's network runs beside the filters through "
                  "../shared/anchors/oidn/oidn_torch.py (needs apt-get install python3-torch "
                  "python3-openimageio; "
                  "its README says where the folder and weights come from)")
      ->check(CLI::ExistingDirectory);
  flt->add_option("--oidn-weights", fargs->oidnWeights,
                  "OIDN's weight file, e.g. rt_hdr_alb_nrm.tza (default $OIDN_WEIGHTS)")
      ->check(CLI::ExistingFile);
  flt->add_option("--folder", fargs->folder,
                  "Where OIDN's input and output images go, removed after (default out)");
  flt->callback(recorded(flt, [fargs] { runBenchFilters(*fargs); }));
}

void addBenchConsistency(CLI::App* bench) {
  const auto [con, cargs] = addCommand<BenchConsistencyArgs>(
      *bench, "consistency",
      "Whether every filter tends to its input as the samples grow: the scene at each --spp "
      "(one seed), each filter's distance (relMSE) to its own input on the whole image and on "
      "the highest-spp input's brightest 0.5% of pixels, the energy it keeps there, and whether "
      "the distances shrink at every step");
  addSceneOptions(con, cargs->scene, cargs->defines);
  addThreadsOption(con, cargs->threads);
  addSppListOption(con, cargs->spps, "Budgets, ascending (default 16,32,64,128,256,512,1024)");
  con->add_option("--seed", cargs->seed, "Seed of every render (default 11)");
  con->callback(recorded(con, [cargs] { runBenchConsistency(*cargs); }));
}

void addBenchAdaptive(CLI::App* bench) {
  const auto [ada, aargs] = addCommand<BenchAdaptiveArgs>(
      *bench, "adaptive",
      "Uniform against adaptive sampling (each error estimate) at equal total samples, with "
      "and without the filter, against a reference: relMSE table and an SVG plot");
  addBenchSceneOptions(ada, *aargs);
  addSppListOption(ada, aargs->spps, "Average spp budgets (default 4,16,64)");
  ada->add_option("--estimators", aargs->estimators,
                  "Error estimates to compare (default variance,halves,filtered)")
      ->delimiter(',');
  ada->add_option("--filter", aargs->filter, "Reconstruction filter (default auto)");
  ada->add_option("--seeds", aargs->seeds,
                  "Every method runs with seeds 1..N; each row is the mean over them, relMSE "
                  "with its min and max, and the ratios are of the means (default 1)")
      ->check(CLI::Range(1, 1000));
  addAdaptiveOptions(ada, aargs->adapt, false);
  ada->add_option("--svg", aargs->svg, "Write the relMSE-against-spp plot here");
  ada->callback(recorded(ada, [aargs] { runBenchAdaptive(*aargs); }));
}

void addBenchCache(CLI::App* bench) {
  const auto [cch, cargs] = addCommand<BenchCacheArgs>(
      *bench, "cache",
      "Path tracing against the irradiance cache (and the cache followed by a filter) at equal "
      "wall time over a range of budgets: relMSE, records, priming and lookup time");
  addBenchSceneOptions(cch, *cargs);
  addSppListOption(cch, cargs->budgets, "Budgets in spp for the ic runs (default 1,2,4,8,16,64)");
  cch->add_option("--filter", cargs->filter, "Filter applied after ic (default auto)");
  addCacheOptions(cch, cargs->cache, true);
  cch->add_option("--svg", cargs->svg, "Write the relMSE-against-seconds plot here");
  cch->callback(recorded(cch, [cargs] { runBenchCache(*cargs); }));
}

void addBenchIntegrators(CLI::App* bench) {
  const auto [itg, iargs] = addCommand<BenchIntegratorsArgs>(
      *bench, "integrators",
      "Integrators at equal wall time (--seconds, each run given that time limit) on each "
      "scene against its reference, alone and through --filter; a relMSE-against-seconds SVG "
      "per scene");
  itg->add_option("scenes", iargs->scenes, "Scene files (default: the three shared scenes)");
  addDefinesOption(itg, iargs->defines);
  itg->add_option("--integrators", iargs->integrators,
                  "Integrators (default path,bdpt,pssmlt,mmlt)")
      ->delimiter(',');
  itg->add_option("--seconds", iargs->seconds, "Time limits (default 2,8,32)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  itg->add_option("--filter", iargs->filter, "Filter applied after each render (default auto)");
  itg->add_option("--svg-prefix", iargs->svgPrefix,
                  "Write PREFIX-SCENE.svg plots (default out/integrators)");
  itg->add_option("--reference-spp", iargs->referenceSpp,
                  "Reference spp when the scene has no TungstenRender.exr (default 4096)")
      ->check(CLI::Range(64, 1 << 24));
  addThreadsOption(itg, iargs->threads);
  itg->callback(recorded(itg, [iargs] {
    if (iargs->scenes.empty())
      for (const char* s : {"cornell-box", "veach-mis", "veach-bidir"})
        iargs->scenes.push_back(std::string(KILN_DATA_DIR) + "/../../shared/scenes/" + s +
                                "/scene.xml");
    runBenchIntegrators(*iargs);
  }));
}

void addBenchMitsuba(CLI::App* bench) {
  const auto [mts, margs] = addCommand<BenchMitsubaArgs>(
      *bench, "mitsuba",
      "Mitsuba 3's own render tests: every scene in the folders of --scenes (mitsuba-data's "
      "tests/scenes) rendered by Kiln with the integrator its name ends in, at --budget samples, "
      "and judged against its RGB reference by Mitsuba's test_renders.py rule (per-pixel "
      "z-tests, Sidak at 0.01, >= 99.75% passing); scenes Kiln refuses print why");
  mts->add_option("--scenes", margs->scenes,
                  "mitsuba-data's tests/scenes folder (e.g. a checkout of "
                  "github.com/mitsuba-renderer/mitsuba-data)")
      ->required()
      ->check(CLI::ExistingDirectory);
  mts->add_option("--budget", margs->budget, "Samples per scene, over its pixels (default 2e6)")
      ->check(CLI::Range(int64_t(1000), int64_t(1) << 40));
  mts->add_option("--seed", margs->seed, "Seed of every render (default 0)");
  addThreadsOption(mts, margs->threads);
  mts->callback(recorded(mts, [margs] { runBenchMitsuba(*margs); }));
}

void addBenchMatrix(CLI::App* bench) {
  const auto [mat, margs] = addCommand<BenchMatrixArgs>(
      *bench, "matrix",
      "Every sampler x mode (uniform, --adaptive) x filter over --spp on each scene against its "
      "reference: equal-sample and equal-time tables, and an HTML report per scene");
  mat->add_option("scenes", margs->scenes, "Scene files (Mitsuba 3 XML)")->required();
  addDefinesOption(mat, margs->defines);
  addSppListOption(mat, margs->spps, "Samples per pixel (default 4,16,64,256)");
  mat->add_option("--filters", margs->filters,
                  "Filters (default box,nlmeans,nfor,auto; box = unfiltered)")
      ->delimiter(',');
  mat->add_option("--samplers", margs->samplers, "Samplers (default independent,sobol)")
      ->delimiter(',');
  mat->add_flag("--adaptive", margs->adaptive,
                "Also adaptive sampling (guided by each filter's own error estimate)");
  mat->add_option("--report", margs->report,
                  "Write DIR/SCENE/index.html with the images, tables and plots");
  mat->add_option("--reference-spp", margs->referenceSpp,
                  "Reference spp when the scene has no TungstenRender.exr beside it (default 4096)")
      ->check(CLI::Range(64, 1 << 24));
  addThreadsOption(mat, margs->threads);
  mat->callback(recorded(mat, [margs] { runBenchMatrix(*margs); }));
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print their figures");
  bench->require_subcommand(1);
  addBenchRays(bench);
  addBenchSpeed(bench);
  addBenchSamplers(bench);
  addBenchFilters(bench);
  addBenchAdaptive(bench);
  addBenchConsistency(bench);
  addBenchCache(bench);
  addBenchIntegrators(bench);
  addBenchMatrix(bench);
  addBenchMitsuba(bench);
}

}  // namespace kiln::cli
