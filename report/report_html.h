// `--report DIR`: a self-contained HTML page comparing images with a
// reference. The linear float pixels are embedded (base64), so the page
// tone-maps them itself: an exposure slider, false-colour error maps, a
// synchronised zoom and pan, click-to-flip between any two images, enlarged
// crops (the user's and those where the images differ most from the
// reference, see difference_crops.h), the metrics table and a
// relMSE-against-seconds plot. Every figure says whether its relMSE is the
// whole image's or a crop's. Nothing is fetched.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/metrics/metrics.h"
#include "report/difference_crops.h"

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
  CropWindow userCrop;         // w == 0: none
  bool metricsOnCrop = false;  // the table's metrics were measured on userCrop
  int differenceCrops = 3;     // automatic crops where the images differ most
  std::string extraHtml;       // more tables (e.g. the bench matrix's), placed after the table
};

// The name a report's title gives a scene or image file: the folder's name for
// a scene.xml or a reference render inside a scene's folder, else the file's
// stem.
std::string sceneNameOf(const std::string& path);

// Writes DIR/index.html (creating DIR), atomically.
void writeReport(const std::string& dir, const ReportData& data);

}  // namespace kiln::cli
