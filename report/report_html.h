// `--report DIR`: a self-contained HTML page comparing images with a
// reference. The linear float pixels are embedded (base64), so the page
// tone-maps them itself: an exposure slider, false-colour error maps, a
// synchronised zoom and pan, click-to-flip between any two images, crops, the
// metrics table and a relMSE-against-seconds plot. Nothing is fetched.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/metrics/metrics.h"

namespace kiln::cli {

struct ReportImage {
  std::string name;
  RGBImage image;
  double seconds = 0, spp = 0;
  std::vector<double> metrics;  // in the order of ReportData::metricNames
};

struct ReportData {
  std::string title;
  RGBImage reference;
  std::vector<ReportImage> images;
  std::vector<std::string> metricNames;
  int cropX = 0, cropY = 0, cropW = 0, cropH = 0;  // cropW == 0: none
  std::string extraHtml;  // more tables (e.g. the bench matrix's), placed after the table
};

// Writes DIR/index.html (creating DIR), atomically.
void writeReport(const std::string& dir, const ReportData& data);

}  // namespace kiln::cli
