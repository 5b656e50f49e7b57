// The reconstruction filter object model, after Open Image Denoise: a filter is
// created by name, given named inputs and parameters, committed (inputs and
// parameters checked, with errors naming what is missing or malformed), then
// executed with a progress callback that may cancel. Every filter also returns
// a per-pixel estimate of its own error (mean squared error per channel).
//
// Inputs: "color", "variance" (of the mean), "halfA", "halfB", "albedo",
// "normal", "depth" (1 channel), "spp" (1 channel); feature variances where
// present ("albedoVariance", "normalVariance", "depthVariance"). With
// "emission" and "restVariance" (and "emissionHalfA/B", "emissionVariance")
// the filter smooths only the colour minus the emission and adds the
// emission back, unfiltered but for the partly covered pixels along a
// light's edge (emission_edges.h).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "reconstruct/filters/plane.h"
#include "render/core/plugin_table.h"

namespace kiln {

// Returns false to cancel; the argument is the fraction done.
using ProgressCallback = std::function<bool(double)>;

class ReconstructionFilter {
 public:
  virtual ~ReconstructionFilter() = default;
  virtual std::string name() const = 0;

  void setInput(const std::string& name, Plane p);
  bool hasInput(const std::string& name) const { return inputs_.count(name) > 0; }
  const Plane& input(const std::string& name) const;
  // Parameters by name; unknown names are an error at commit().
  void setParameter(const std::string& name, double value);
  // For a filter run inside another on inputs that filter clamped already
  // (auto's candidates): the colour and halves before that clamp, which
  // then stand for this filter's own unclamped(). Not copied: they must
  // outlive execute().
  void setUnclamped(const std::map<std::string, Plane>* planes) { unclampedFrom_ = planes; }
  // Checks inputs and parameters; throws kiln::Error saying what is wrong.
  // The inputs are then prepared in place (the emission split off, the
  // fireflies clamped); committing again after a parameter change keeps
  // the split and clamps again from the colour as it was, where the filter
  // kept it (keepsUnclamped), and otherwise asks for the inputs again.
  void commit();
  // Runs the filter; returns false when the callback cancelled.
  bool execute(const ProgressCallback& progress = {});
  const Plane& output() const { return output_; }
  const Plane& errorEstimate() const { return error_; }
  // The estimate to choose between filters by (what `auto` blends on):
  // the dual-buffer MSE over 7 x 7 pixels with the squared bias averaged
  // before it is clamped (dualBufferMSESmoothed). The reported estimate
  // above tracks the true error better pixel by pixel (on the Cornell box
  // at 128^2, nfor's r = 0.89 against 0.72); this one is not inflated where
  // the true error is small.
  const Plane& selectionEstimate() const { return selection_; }
  // What the firefly clamp took from the colour (empty when it did not
  // run); both estimates above count its square.
  const Plane& clampRemoved() const { return removed_; }
  // The expected squared error of the emission execute() added back, per
  // pixel (its variance of the mean; on a light's smoothed edge, the
  // smoothed value's), before the 5 x 5 smoothing both estimates take;
  // empty without an emission input.
  const Plane& emissionError() const { return emissionError_; }
  // Seconds the last execute() spent on the output alone, without the error
  // estimate (which, for most filters, filters both halves again).
  double outputSeconds() const { return outputSeconds_; }
  // The reported estimate is smoothed over its pixels as absolute squared
  // errors (the default: it then tracks the true squared error around each
  // pixel), or relative to each pixel's colour squared (relativeBoxBlur), so
  // that a bright pixel's error does not land on its dim neighbours, whose
  // relative error it would overstate by orders of magnitude beside a
  // light: what adaptive sampling reads. The output is the same either way.
  void setRelativeErrorSmoothing(bool on) { relativeSmoothing_ = on; }
  bool relativeErrorSmoothing() const { return relativeSmoothing_; }
  // Warnings collected by commit/execute (e.g. sanitised NaN input).
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Parameter names with their defaults and a one-line description each.
  struct ParameterInfo {
    std::string name;
    double defaultValue;
    std::string description;
  };
  virtual std::vector<ParameterInfo> parameters() const { return {}; }
  virtual std::vector<std::string> requiredInputs() const { return {"color", "variance"}; }
  // The default of the shared `fireflies` parameter (0: off). On for every
  // filter but box: any filter spreads an outlier over its window (a
  // regression over the whole window, NL-means and the bilateral over the
  // pixels its patch resembles, in squares), and a blend of candidates
  // passes one candidate's outlier through (figures in
  // docs/reconstruction.md).
  virtual double defaultFireflies() const { return 5; }
  // The default of the shared `emission_edges` parameter: how many pixels
  // either side a light's edge pixel is smoothed along the edge
  // (emission_edges.h; 0: the emission is added back as it is).
  static constexpr double kEmissionEdgesRadius = 5;

 protected:
  // Filters `color` (with its `variance` of the mean) into `out`. Features
  // come from inputs(). Called on the full image and on each half buffer.
  virtual void filter(const Plane& color, const Plane& variance, Plane& out,
                      const ProgressCallback& progress) = 0;
  double param(const std::string& name) const;
  // A filter that knows its error better (nfor, auto) fills `error` and
  // `selection` and returns true; otherwise the dual-buffer estimates of
  // its filtered halves are used.
  virtual bool ownErrorEstimate(Plane& error, Plane& selection) {
    (void)error;
    (void)selection;
    return false;
  }
  // The inputs as set (sanitised after commit), for filters that run others.
  const std::map<std::string, Plane>& allInputs() const { return inputs_; }
  // The colour and halves as they were before the firefly clamp: kept only
  // for a filter whose keepsUnclamped() says it reads them, and empty when
  // the clamp did not run.
  const std::map<std::string, Plane>& unclamped() const {
    return unclampedFrom_ ? *unclampedFrom_ : unclamped_;
  }
  virtual bool keepsUnclamped() const { return false; }
  // A reported squared-error estimate smoothed over (2r+1)^2 pixels, as
  // setRelativeErrorSmoothing says.
  Plane smoothReported(const Plane& mse, int r) const;

 private:
  void splitEmission();
  void sanitise();
  void prepareHalves();
  void clampFireflies();
  void estimateError(const ProgressCallback& progress);
  std::map<std::string, Plane> inputs_;
  std::map<std::string, double> params_;
  Plane output_, error_, selection_;
  Plane emission_, emissionVariance_;  // split off by commit(), added back by execute()
  Plane emissionError_;
  Plane removed_;  // what the firefly clamp took from the colour
  std::map<std::string, Plane> unclamped_;
  const std::map<std::string, Plane>* unclampedFrom_ = nullptr;
  std::vector<std::string> warnings_;
  bool committed_ = false;
  bool prepared_ = false;  // commit() split and sanitised the inputs as set
  bool relativeSmoothing_ = false;
  double outputSeconds_ = 0;
};

// A filter whose output blends candidates by their error estimates (nfor,
// auto): filter() leaves the same blends of the candidates' reported and
// selection estimates in blendError_ and blendSelection_, and these are its
// own estimates.
class BlendingFilter : public ReconstructionFilter {
 protected:
  bool ownErrorEstimate(Plane& error, Plane& selection) override;
  // Radius of the box blur on the reported estimate (0: none).
  virtual int reportBlur() const { return 0; }
  Plane blendError_, blendSelection_;
};

// Per pixel and channel, blends candidate outputs with weights
// (min error / error)^sharpness; `error` gets the same blend of the errors.
// `weights`, when given, receives each candidate's normalised weights (to
// blend other planes, such as the candidates' half buffers, alike).
void blendByError(const std::vector<Plane>& outputs, const std::vector<Plane>& errors,
                  double sharpness, Plane& out, Plane& error,
                  std::vector<Plane>* weights = nullptr);
// The same, the candidates weighed by `selection` (estimates smoothed for
// choosing) while `error` blends `errors` (those smoothed for reporting).
void blendByError(const std::vector<Plane>& outputs, const std::vector<Plane>& selection,
                  const std::vector<Plane>& errors, double sharpness, Plane& out, Plane& error,
                  std::vector<Plane>* weights = nullptr);

// Per pixel and channel, the sum of planes[k] * weights[k]: other planes
// blended alike with the weights a blendByError chose.
Plane blendByWeights(const std::vector<Plane>& planes, const std::vector<Plane>& weights);

// The filter table (filters/registry.cpp); each filter lists its own
// parameters (ReconstructionFilter::parameters).
using FilterFactory = std::unique_ptr<ReconstructionFilter> (*)();
const PluginTable<FilterFactory>& filterTable();
std::vector<std::string> filterNames();
// Each filter's summary and parameters with their defaults.
std::vector<PluginDoc> filterDocs();
// Throws kiln::Error for an unknown name, listing the known ones.
std::unique_ptr<ReconstructionFilter> createFilter(const std::string& name);

}  // namespace kiln
