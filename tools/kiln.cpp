// The `kiln` command-line tool: one subcommand per pipeline stage.
#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "pipeline/version.h"
#include "render/core/error.h"
#include "tools/bench_record.h"
#include "tools/commands.h"
#include "tools/typo_hint.h"

namespace {

// The filters allocate and free many image-sized buffers. glibc would map
// each afresh and trim freed heap back to the kernel, and every page is
// then faulted in again; keeping freed memory in the heap avoids that.
void keepFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

// Image-sized buffers are touched page by page as they fill; on a virtual
// machine each 4 KiB page fault is costly, and a 2048x2048 film is a million
// of them. glibc offers its large blocks (and heap) to the kernel as
// transparent huge pages only when told so by a tunable read at start-up,
// and the kernel here gives them only on request, so kiln restarts itself
// once with it set
// (the same process: exec keeps the pid, the arguments and the rest of the
// environment). Where exec fails, kiln runs on without it.
void useHugePagesForTheHeap(char** argv) {
  constexpr const char* kTunable = "glibc.malloc.hugetlb=1";
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  if (current.find("glibc.malloc.hugetlb") != std::string::npos) return;
  const std::string value = current.empty() ? kTunable : current + ":" + kTunable;
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
}

// CLI11 lets a repeatable option take every argument that follows it, so
// `kiln render -D resx=64 scene.xml` would read the scene as a second -D. Each
// occurrence of a named repeatable option takes one value (lists go
// comma-separated where an option says so); positionals keep taking the rest.
void oneValuePerOccurrence(CLI::App& app) {
  for (CLI::Option* opt : app.get_options())
    if (opt->nonpositional() &&
        opt->get_items_expected_max() >= CLI::detail::expected_max_vector_size)
      opt->allow_extra_args(false);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    oneValuePerOccurrence(*sub);
}

void addCommands(CLI::App& app) {
  app.set_version_flag("--version", std::string("kiln ") + KILN_VERSION);
  app.require_subcommand(1);
  kiln::cli::addRenderCommand(app);
  kiln::cli::addAdaptCommand(app);
  kiln::cli::addMergeCommand(app);
  kiln::cli::addFarmCommand(app);
  kiln::cli::addCacheCommand(app);
  kiln::cli::addReconstructCommand(app);
  kiln::cli::addCompareCommand(app);
  kiln::cli::addBenchCommand(app);
  kiln::cli::addListCommand(app);
  app.footer("Run `kiln COMMAND --help` for a command's options.");
  oneValuePerOccurrence(app);
}

// Parses and runs the command; the exit status: 0, 1 for an error, 2 for a
// command line that does not parse, 130 when interrupted.
int run(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string hint = kiln::cli::typoHint(app, argc, argv);
    std::fprintf(stderr, "kiln: error: %s\nRun `kiln --help` or `kiln COMMAND --help`.\n",
                 hint.empty() ? e.what() : hint.c_str());
    return 2;
  } catch (const kiln::cli::Interrupted& e) {
    std::fprintf(stderr, "kiln: %s\n", e.what());
    return 130;
  } catch (const kiln::Error& e) {
    std::fprintf(stderr, "kiln: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kiln: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef KILN_RECONSTRUCT_AVX2
  if (!__builtin_cpu_supports("avx2")) {
    std::fprintf(stderr,
                 "kiln: error: this build's filters need AVX2, which this CPU lacks; rebuild "
                 "with `cmake -DKILN_AVX2=OFF`\n");
    return 1;
  }
#endif
  useHugePagesForTheHeap(argv);
  keepFreedMemory();
  CLI::App app{
      "Kiln: a Monte Carlo rendering pipeline for low-sample-count renders.\n"
      "Render a Mitsuba 3 scene into a multi-layer EXR of per-pixel statistics and AOVs.",
      "kiln"};
  addCommands(app);
  kiln::cli::setCommandLine(argc, argv);
  return run(app, argc, argv);
}
