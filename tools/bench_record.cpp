#include "tools/bench_record.h"

#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <thread>

#include "pipeline/version.h"
#include "render/core/error.h"
#include "render/io/image_io.h"

namespace kiln::cli {

namespace {

std::string& commandLineText() {
  static std::string text;
  return text;
}

// Runs `run` with stdout going to a temporary file; returns what it printed.
// stdout is restored whatever `run` throws.
std::string captureStdout(const std::function<void()>& run) {
  std::fflush(stdout);
  std::unique_ptr<FILE, int (*)(FILE*)> tmp(std::tmpfile(), &std::fclose);
  if (!tmp) throw Error("--record: cannot create a temporary file");
  const int saved = dup(STDOUT_FILENO);
  dup2(fileno(tmp.get()), STDOUT_FILENO);
  struct Restore {
    int fd;
    ~Restore() {
      std::fflush(stdout);
      dup2(fd, STDOUT_FILENO);
      close(fd);
    }
  };
  {
    Restore restore{saved};
    run();
  }
  std::string text;
  std::rewind(tmp.get());
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, tmp.get())) > 0;) text.append(buf, n);
  return text;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return text;
}

}  // namespace

void setCommandLine(int argc, const char* const* argv) {
  std::string text = "kiln";
  for (int i = 1; i < argc; ++i) text += std::string(" ") + argv[i];
  commandLineText() = text;
}

std::function<void()> recorded(CLI::App* bench, std::function<void()> run) {
  auto file = std::make_shared<std::string>();
  bench->add_option("--record", *file,
                    "Also write what the bench prints to this Markdown file (e.g. "
                    "docs/bench/NAME.md), headed by the command that measured it");
  return [file, run] {
    if (file->empty()) return run();
    checkWritable(*file);
    const std::string text = captureStdout(run);
    std::fwrite(text.data(), 1, text.size(), stdout);
    writeTextFile(*file, "# `" + commandLineText() + "`\n\nMeasured " + utcNow() + " on " +
                             std::to_string(std::thread::hardware_concurrency()) +
                             " cores with kiln " + KILN_VERSION +
                             "; written by that command's `--record`.\n\n```\n" + text + "```\n");
  };
}

}  // namespace kiln::cli
