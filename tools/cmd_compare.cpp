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
#include "tools/option_groups.h"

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

struct Crop {
  bool active = false;
  int x = 0, y = 0, w = 0, h = 0;
};

struct Row {
  std::string name;
  double seconds, spp;
  std::vector<double> values;
  size_t nonFinite;
  RGBImage image, reference;  // uncropped, for the report
  std::string scene;          // the scene file that rendered it, if it says
};

// The metric names of every --metric (comma-separated lists too), each
// checked before any work; all metrics when none is named.
std::vector<std::string> metricsOf(const CompareArgs& a) {
  std::vector<std::string> metrics;
  for (const std::string& m : a.metrics) {
    std::stringstream ss(m);
    for (std::string part; std::getline(ss, part, ',');)
      if (!part.empty()) metrics.push_back(part);
  }
  if (metrics.empty()) metrics = metricNames();
  RGBImage probe;
  for (const auto& m : metrics) {
    bool known = false;
    for (const auto& n : metricNames()) known = known || n == m;
    if (!known) metricByName(m, probe, probe);
  }
  return metrics;
}

void checkOutputs(const CompareArgs& a) {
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
}

Crop cropOf(const std::string& text) {
  Crop c;
  if (text.empty()) return c;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d", &c.x, &c.y, &c.w, &c.h) != 4)
    throw Error("--crop " + text + ": write --crop x,y,w,h");
  c.active = true;
  return c;
}

// The reference at the image's size: itself, or box-downsampled when an
// integer multiple larger.
RGBImage referenceFor(const RGBImage& ref, const RGBImage& x, const std::string& path) {
  if (ref.width == x.width && ref.height == x.height) return ref;
  const int f = ref.width / x.width;
  if (f < 2 || ref.width != f * x.width || ref.height != f * x.height)
    throw Error(path, 0,
                "is " + std::to_string(x.width) + "x" + std::to_string(x.height) +
                    " but the reference is " + std::to_string(ref.width) + "x" +
                    std::to_string(ref.height) +
                    "; sizes must match or the reference be an integer multiple");
  std::fprintf(stderr, "kiln: warning: %s: reference box-downsampled by %d to %dx%d\n",
               path.c_str(), f, x.width, x.height);
  return boxDownsample(ref, f);
}

Row measure(const std::string& path, const RGBImage& ref, const std::vector<std::string>& metrics,
            const Crop& c, bool keepImages) {
  const Image img = readImageChannels(path, {"R", "G", "B"});
  RGBImage x = rgbOf(img, path);
  RGBImage r = referenceFor(ref, x, path);
  Row row{path, 0, metaNumber(img, "kiln:spp"), {}, 0, {}, {}, {}};
  if (auto it = img.metadata.find("kiln:scene"); it != img.metadata.end()) row.scene = it->second;
  if (keepImages) {
    row.image = x;
    row.reference = r;
  }
  if (c.active) {
    x = crop(x, c.x, c.y, c.w, c.h);
    r = crop(r, c.x, c.y, c.w, c.h);
  }
  const double s = metaNumber(img, "kiln:seconds"), fs = metaNumber(img, "kiln:filterSeconds");
  row.seconds = (std::isnan(s) ? 0 : s) + (std::isnan(fs) ? 0 : fs);
  if (std::isnan(s) && std::isnan(fs)) row.seconds = NAN;
  for (float v : x.rgb) row.nonFinite += !std::isfinite(v);
  for (const auto& m : metrics) row.values.push_back(metricByName(m, x, r));
  return row;
}

void printTable(const std::vector<Row>& rows, const std::vector<std::string>& metrics) {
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
}

std::string csvOf(const std::vector<Row>& rows, const std::vector<std::string>& metrics) {
  std::ostringstream o;
  o << "image,seconds,spp";
  for (const auto& m : metrics) o << "," << m;
  o << "\n";
  for (const Row& r : rows) {
    o << r.name << "," << r.seconds << "," << r.spp;
    for (double v : r.values) o << "," << v;
    o << "\n";
  }
  return o.str();
}

std::string jsonOf(const std::string& ref, const std::vector<Row>& rows,
                   const std::vector<std::string>& metrics) {
  auto num = [](double v) {
    std::ostringstream s;
    if (std::isfinite(v))
      s << v;
    else
      s << "null";
    return s.str();
  };
  std::ostringstream o;
  o << "{\"reference\": \"" << ref << "\", \"images\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    o << "  {\"image\": \"" << r.name << "\", \"seconds\": " << num(r.seconds)
      << ", \"spp\": " << num(r.spp);
    for (size_t k = 0; k < metrics.size(); ++k)
      o << ", \"" << metrics[k] << "\": " << num(r.values[k]);
    o << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
  }
  o << "]}\n";
  return o.str();
}

// The report's title names the scene: the one the reference says rendered it,
// else the images', else the reference file's.
std::string sceneTitle(const Image& ref, const std::string& refPath, const std::vector<Row>& rows) {
  if (auto it = ref.metadata.find("kiln:scene"); it != ref.metadata.end())
    return sceneNameOf(it->second);
  for (const Row& r : rows)
    if (!r.scene.empty()) return sceneNameOf(r.scene);
  return sceneNameOf(refPath);
}

void writeCompareReport(const CompareArgs& a, const std::string& title, std::vector<Row>& rows,
                        const std::vector<std::string>& metrics, const Crop& c) {
  ReportData d;
  d.title = "kiln compare: " + title;
  d.reference = rows.front().reference;
  d.metricNames = metrics;
  if (c.active) {
    d.userCrop = {c.x, c.y, c.w, c.h};
    d.metricsOnCrop = true;
  }
  for (Row& r : rows) {
    if (r.reference.width != d.reference.width)
      throw Error(r.name, 0, "the report needs every image at one size");
    d.images.push_back({r.name, std::move(r.image), r.seconds, r.spp, r.values});
  }
  writeReport(a.report, d);
  std::printf("wrote %s/index.html\n", a.report.c_str());
}

void runCompare(const CompareArgs& a) {
  const std::vector<std::string> metrics = metricsOf(a);
  checkOutputs(a);
  const Crop c = cropOf(a.crop);
  const Image refImage = readImageChannels(a.ref, {"R", "G", "B"});
  const RGBImage ref = rgbOf(refImage, a.ref);
  size_t badRef = 0;
  for (float v : ref.rgb) badRef += !std::isfinite(v);
  if (badRef)
    throw Error(a.ref, 0,
                "the reference has " + std::to_string(badRef) +
                    " NaN or infinite values in R, G, B; every metric would be meaningless. "
                    "Use a finite reference");
  std::vector<Row> rows;
  for (const std::string& path : a.images)
    rows.push_back(measure(path, ref, metrics, c, !a.report.empty()));
  printTable(rows, metrics);
  if (!a.csv.empty()) writeTextFile(a.csv, csvOf(rows, metrics));
  if (!a.json.empty()) writeTextFile(a.json, jsonOf(a.ref, rows, metrics));
  if (!a.report.empty()) writeCompareReport(a, sceneTitle(refImage, a.ref, rows), rows, metrics, c);
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  const std::string names = joinNames(metricNames());
  const auto [cmd, args] = addCommand<CompareArgs>(
      app, "compare",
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
                  "Write a self-contained HTML report into this folder, titled with the "
                  "scene's name: images side by side in panes of their aspect ratio with "
                  "synchronised zoom/pan, flip, exposure, error maps, enlarged crops (--crop's "
                  "and the three windows where the images differ most from the reference, each "
                  "labelled with its own relMSE), the table and a relMSE-against-seconds plot");
  cmd->callback([args] { runCompare(*args); });
}

}  // namespace kiln::cli
