// `kiln compare`: error metrics of images against a reference, as a table
// (with each image's seconds and spp from its metadata), CSV or JSON.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "reconstruct/metrics/metrics.h"
#include "render/core/error.h"
#include "report/report_html.h"
#include "tools/commands.h"

namespace kiln::cli {

namespace {

struct CompareArgs {
  std::string ref, crop, csv, json, report;
  std::vector<std::string> images, metrics;
};

double metaNumber(const Image& img, const std::string& key) {
  auto it = img.metadata.find(key);
  if (it == img.metadata.end()) return NAN;
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    return NAN;
  }
}

void runCompare(const CompareArgs& a) {
  std::vector<std::string> metrics;
  for (const std::string& m : a.metrics) {
    std::stringstream ss(m);
    for (std::string part; std::getline(ss, part, ',');)
      if (!part.empty()) metrics.push_back(part);
  }
  if (metrics.empty()) metrics = metricNames();
  RGBImage probe;  // validates the names before any work
  for (const auto& m : metrics) {
    bool known = false;
    for (const auto& n : metricNames()) known = known || n == m;
    if (!known) metricByName(m, probe, probe);
  }
  if (!a.csv.empty()) checkWritable(a.csv);
  if (!a.json.empty()) checkWritable(a.json);
  if (!a.report.empty()) {
    // The folder is made when the report is written; until then its parent
    // must be writable.
    if (std::filesystem::is_directory(a.report))
      checkWritable((std::filesystem::path(a.report) / "index.html").string());
    else
      checkWritable(a.report);
  }
  int cx = 0, cy = 0, cw = 0, ch = 0;
  if (!a.crop.empty() && std::sscanf(a.crop.c_str(), "%d,%d,%d,%d", &cx, &cy, &cw, &ch) != 4)
    throw Error("--crop " + a.crop + ": write --crop x,y,w,h");

  RGBImage ref = rgbOf(readImage(a.ref), a.ref);
  struct Row {
    std::string name;
    double seconds, spp;
    std::vector<double> values;
    size_t nonFinite;
    RGBImage image, reference;  // uncropped, for the report
  };
  std::vector<Row> rows;
  for (const std::string& path : a.images) {
    const Image img = readImage(path);
    RGBImage x = rgbOf(img, path);
    RGBImage r = ref;
    if (r.width != x.width || r.height != x.height) {
      const int f = r.width / x.width;
      if (f < 2 || r.width != f * x.width || r.height != f * x.height)
        throw Error(path, 0,
                    "is " + std::to_string(x.width) + "x" + std::to_string(x.height) +
                        " but the reference is " + std::to_string(r.width) + "x" +
                        std::to_string(r.height) +
                        "; sizes must match or the reference be an integer multiple");
      std::fprintf(stderr, "kiln: warning: %s: reference box-downsampled by %d to %dx%d\n",
                   path.c_str(), f, x.width, x.height);
      r = boxDownsample(r, f);
    }
    Row row{path, 0, metaNumber(img, "kiln:spp"), {}, 0, {}, {}};
    if (!a.report.empty()) {
      row.image = x;
      row.reference = r;
    }
    if (!a.crop.empty()) {
      x = crop(x, cx, cy, cw, ch);
      r = crop(r, cx, cy, cw, ch);
    }
    const double s = metaNumber(img, "kiln:seconds"), fs = metaNumber(img, "kiln:filterSeconds");
    row.seconds = (std::isnan(s) ? 0 : s) + (std::isnan(fs) ? 0 : fs);
    if (std::isnan(s) && std::isnan(fs)) row.seconds = NAN;
    for (float v : x.rgb) row.nonFinite += !std::isfinite(v);
    for (const auto& m : metrics) row.values.push_back(metricByName(m, x, r));
    rows.push_back(std::move(row));
  }
  std::printf("%-36s %9s %7s", "image", "seconds", "spp");
  for (const auto& m : metrics) std::printf(" %11s", m.c_str());
  std::printf("\n");
  for (const Row& r : rows) {
    std::printf("%-36s %9.3f %7.0f", r.name.c_str(), r.seconds, r.spp);
    for (double v : r.values) std::printf(" %11.4g", v);
    std::printf("\n");
    if (r.nonFinite)
      std::fprintf(stderr, "kiln: warning: %s: %zu non-finite values, counted as 0\n",
                   r.name.c_str(), r.nonFinite);
  }
  if (!a.csv.empty()) {
    std::ostringstream o;
    o << "image,seconds,spp";
    for (const auto& m : metrics) o << "," << m;
    o << "\n";
    for (const Row& r : rows) {
      o << r.name << "," << r.seconds << "," << r.spp;
      for (double v : r.values) o << "," << v;
      o << "\n";
    }
    writeTextFile(a.csv, o.str());
  }
  if (!a.json.empty()) {
    auto num = [](double v) {
      std::ostringstream s;
      if (std::isfinite(v))
        s << v;
      else
        s << "null";
      return s.str();
    };
    std::ostringstream o;
    o << "{\"reference\": \"" << a.ref << "\", \"images\": [\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      o << "  {\"image\": \"" << r.name << "\", \"seconds\": " << num(r.seconds)
        << ", \"spp\": " << num(r.spp);
      for (size_t k = 0; k < metrics.size(); ++k)
        o << ", \"" << metrics[k] << "\": " << num(r.values[k]);
      o << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    o << "]}\n";
    writeTextFile(a.json, o.str());
  }
  if (!a.report.empty()) {
    ReportData d;
    d.title = "kiln compare: " + a.ref;
    d.reference = rows.front().reference;
    d.metricNames = metrics;
    if (!a.crop.empty()) {
      d.cropX = cx, d.cropY = cy, d.cropW = cw, d.cropH = ch;
    }
    for (Row& r : rows) {
      if (r.reference.width != d.reference.width)
        throw Error(r.name, 0, "the report needs every image at one size");
      d.images.push_back({r.name, std::move(r.image), r.seconds, r.spp, r.values});
    }
    writeReport(a.report, d);
    std::printf("wrote %s/index.html\n", a.report.c_str());
  }
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  const std::string names = joinNames(metricNames());
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Error metrics of images against a reference: a table with each image's seconds and spp "
      "from its metadata; a larger reference is box-downsampled");
  cmd->add_option("--ref", args->ref, "Reference image (any format OIIO reads)")->required();
  cmd->add_option("images", args->images, "Images to compare")->required();
  cmd->add_option("--metric", args->metrics,
                  "Metrics, comma-separated or repeated: " + names + " (default all)");
  cmd->add_option("--crop", args->crop, "Compare only the crop x,y,w,h");
  cmd->add_option("--csv", args->csv, "Also write the table as CSV here");
  cmd->add_option("--json", args->json, "Also write the table as JSON here");
  cmd->add_option("--report", args->report,
                  "Write a self-contained HTML report into this folder: images side by side "
                  "with synchronised zoom/pan, flip, exposure, error maps, crops, the table and "
                  "a relMSE-against-seconds plot");
  cmd->callback([args] { runCompare(*args); });
}

}  // namespace kiln::cli
