// The reconstruction filter table: one row per filter.
#include <cstdio>
#include <memory>

#include "reconstruct/filters/atrous.h"
#include "reconstruct/filters/auto.h"
#include "reconstruct/filters/bilateral.h"
#include "reconstruct/filters/box.h"
#include "reconstruct/filters/filter.h"
#include "reconstruct/filters/nfor.h"
#include "reconstruct/filters/nlmeans.h"

namespace kiln {

namespace {
template <class T>
std::unique_ptr<ReconstructionFilter> make() {
  return std::make_unique<T>();
}

std::string formatNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}
}  // namespace

const PluginTable<FilterFactory>& filterTable() {
  static const PluginTable<FilterFactory> table(
      "filter",
      {
          {{"box", "the identity: the unfiltered per-pixel mean", {}}, make<BoxFilter>},
          {{"gaussian", "a Gaussian blur blended back toward the input by its variance", {}},
           make<GaussianFilter>},
          {{"bilateral", "joint bilateral filter guided by albedo, normal and depth", {}},
           make<BilateralFilter>},
          {{"nlmeans", "dual-buffer non-local means (Rousselle et al. 2012)", {}},
           make<NLMeansFilter>},
          {{"atrous", "edge-avoiding A-Trous wavelets (Dammertz et al. 2010)", {}},
           make<AtrousFilter>},
          {{"nfor", "nonlinearly weighted first-order regression (Bitterli et al. 2016)", {}},
           make<NFORFilter>},
          {{"auto", "box and nfor blended per pixel by their own error estimates", {}},
           make<AutoFilter>},
      });
  return table;
}

std::vector<std::string> filterNames() {
  return filterTable().names();
}

std::vector<PluginDoc> filterDocs() {
  std::vector<PluginDoc> docs;
  for (const auto& entry : filterTable().entries()) {
    PluginDoc doc = entry.doc;
    const auto filter = entry.create();
    doc.parameters.push_back({"fireflies", "float", formatNumber(filter->defaultFireflies()),
                              ">= 0",
                              "clamp a pixel brighter than its 3x3 median by more than k sigma "
                              "n^(1/4) (0: off)"});
    doc.parameters.push_back(
        {"emission_edges", "int", formatNumber(ReconstructionFilter::kEmissionEdgesRadius),
         "0 - 16",
         "smooth a seen light's partly covered edge pixels along the edge, this many pixels "
         "either side, by how far their spread exceeds their noise (0: the emission as "
         "sampled)"});
    for (const auto& p : filter->parameters()) {
      doc.parameters.push_back({p.name, "float", formatNumber(p.defaultValue), "", p.description});
    }
    docs.push_back(doc);
  }
  return docs;
}

std::unique_ptr<ReconstructionFilter> createFilter(const std::string& name) {
  return filterTable().find(name).create();
}

}  // namespace kiln
