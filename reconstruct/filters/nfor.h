// Nonlinearly weighted first-order regression (Bitterli, Rousselle, Moon et
// al. 2016, "Nonlinearly Weighted First-order Regression for Denoising Monte
// Carlo Renderings"), following its sections:
//  4.1 feature prefiltering: each feature's half buffers are cross-filtered
//      with NL-means weights from the other half and averaged;
//  4.2 collaborative first-order regression: per pixel, a weighted least
//      squares fit of the colour against the prefiltered features over a
//      window, weights from NL-means on the *other* half's colour, and every
//      pixel of the window accumulates the window's prediction. A window's
//      prediction reaches each pixel with the smaller of the two directions'
//      NL-means weights (`symmetric`): variance cancellation is one-sided,
//      and a noisy pixel's window would otherwise take in its dim, clean
//      neighbours (a highlight spreading into its tail). The weights' patch
//      distances normalise a colour difference by 2 sqrt(Var_p Var_q), not
//      by the difference's variance Var_p + Var_q as NL-means does
//      (`geometric`): the two agree where the noise levels agree, and where
//      they differ by a large factor (a glossy highlight's noisy pixels
//      beside nearly exact dark housing, with the same albedo and normal)
//      the pixels count as unlike instead of the dark one borrowing the
//      bright one's variance and taking in its light. The variance in
//      the weights is smoothed only among pixels with like features
//      (`var_feature`), so a light's edge does not lend its variance to the
//      unlit gap beside it. Windows are centred on every `stride`-th pixel,
//      plus every pixel those windows weigh below its own window's 1, so no
//      pixel loses its own fit. The regression is regularised by a small
//      ridge and, per feature, by that feature's own variance summed over
//      the window (`feature_noise`): a ridge alone shrinks the coefficients
//      of exact features few pixels of a window carry, and without the
//      variance term a light's edge regresses on its noisy albedo;
//  4.3 bandwidth selection: the regression runs at NL-means sensitivities
//      k_low and k_high (the paper's two) and k_wide, and per pixel the
//      candidates are blended by the inverse of their dual-buffer MSE
//      estimates (box-blurred, to the `sharpness` power: near the paper's
//      binary selection, without its seams);
//  5.4 the second pass: the selected halves of the first pass guide a second
//      regression of themselves (each with weights from the other, larger
//      patches and window: the guide is far less noisy now), blended with the
//      first pass's output by the same error estimate (`second_scale`).
// Then coarser scales (`coarse`, coarse_scale.h): nfor on the inputs
// downsampled by two (and again) moves the output's low frequencies toward
// its own by a fixed gain where features and colour agree, which removes
// most of the blotches of residual noise wider than the window.
// The paper's NL-means filtering of the selection maps is replaced by the
// smoothing of the MSE estimates. Half A is filtered with weights from B and
// vice versa; the output is their mean. As the variance falls the NL-means
// weights of any real difference vanish, the window shrinks to the pixel and
// the output tends to the input: consistent. How each default was chosen,
// with its figures, is in docs/reconstruction.md.
#pragma once

#include "reconstruct/filters/coarse_scale.h"
#include "reconstruct/filters/filter.h"

namespace kiln {

class NFORFilter final : public BlendingFilter {
 public:
  std::string name() const override { return "nfor"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"radius", 4, "regression window radius"},
            {"patch", 1, "NL-means patch radius for the regression weights"},
            {"second_patch", 3, "the same for the second pass"},
            {"second_radius", 6, "the second pass's regression window radius"},
            {"second_stride", 3, "the second pass's window stride"},
            {"ridge", 1e-4, "ridge regularisation, relative to the window's weight"},
            {"feature_noise", 1,
             "each feature's variance, times this, regularises its coefficient too"},
            {"spatial", 0, "1: the screen-space offsets are regressors too; 0: the features only"},
            {"stride", 2, "windows centred on every stride-th pixel (and on pixels they miss)"},
            {"select_blur", 1, "radius of the box blur on the candidates' MSE estimates"},
            {"sharpness", 8, "candidates blended by their estimated MSE to this power"},
            {"k_low", 0.5, "the most selective NL-means sensitivity of the candidates"},
            {"k_high", 1.0, "a less selective one"},
            {"k_wide", 2.0, "a third, still less selective candidate; 0: two candidates"},
            {"second_pass", 1, "1: the second filtering pass (sec. 5.4); 0: the first only"},
            {"second_scale", 0.2,
             "the second pass's error estimate is scaled by this where the passes are blended"},
            {"symmetric", 1,
             "1: a window's prediction reaches a pixel with the smaller of the two "
             "directions' NL-means weights; 0: with the centre's"},
            {"geometric", 1,
             "1: the regression weights' patch distances normalise a difference by "
             "2 sqrt(Var_p Var_q); 0: by Var_p + Var_q (Rousselle et al. 2012)"},
            {"var_radius", 2, "radius of the variance smoothing for the NL-means weights"},
            {"var_feature", 0.01,
             "the variance smoothing weighs neighbours by exp(-d^2 / var_feature), d their "
             "feature distance at unit spread; 0: a plain box"},
            {"feature_radius", 5, "NL-means window radius of the feature prefilter (sec. 4.1)"},
            {"feature_patch", 1, "its patch radius"},
            {"feature_k", 0.5, "its sensitivity"},
            {"coarse", 2,
             "coarser scales (each half the last's size) whose nfor output moves the finer "
             "one's low frequencies where features and colour agree; 0: none"},
            {"coarse_gain", kCoarseGain,
             "how far a coarser scale moves them, in (0, 1] (4/5: the inverse-variance weight "
             "of a quarter of the variance)"},
            {"tile_mb", 128,
             "megabytes of window weights computed at a time (rows of the image; two such "
             "tiles are held): bounds the memory on large frames; the output is the same up to "
             "rounding"}};
  }
  std::vector<std::string> requiredInputs() const override {
    return {"color", "variance", "halfA", "halfB"};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
  int reportBlur() const override;
  // The coarse scale clamps fireflies at its own scale, from the colour
  // before the fine clamp.
  bool keepsUnclamped() const override { return param("coarse") > 0; }

 private:
  void coarseScale(int scales, float gain, Plane& out, const Plane& outA, const Plane& outB);
};

}  // namespace kiln
