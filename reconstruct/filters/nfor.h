// Nonlinearly weighted first-order regression (Bitterli, Rousselle, Moon et
// al. 2016, "Nonlinearly Weighted First-order Regression for Denoising Monte
// Carlo Renderings"), following its sections:
//  4.1 feature prefiltering: each feature's half buffers are cross-filtered
//      with NL-means weights from the other half and averaged;
//  4.2 collaborative first-order regression: per pixel, a weighted least
//      squares fit of the colour against the prefiltered features over a
//      window, weights from NL-means on the *other* half's colour, and every
//      pixel of the window accumulates the window's prediction (ridge
//      regularisation keeps constant or collinear features harmless). A
//      window's prediction reaches each pixel with the smaller of the two
//      directions' NL-means weights (`symmetric`): variance cancellation
//      is one-sided, and a noisy pixel's window would otherwise take in its
//      dim, clean neighbours (veach-mis's highlights: 1.30e-2 -> 0.74e-2 at
//      16 spp; 1.70e-2 -> 1.01e-2 with another seed). The variance in the
//      weights is smoothed over 5 x 5 only among pixels with like features
//      (`var_feature`), so a light's edge does not lend its variance to the
//      unlit gap beside it (the Cornell box: 5.77e-4 -> 4.68e-4). The
//      windows are centred on every second pixel in x and y (`stride`), plus
//      every pixel those windows weigh below its own window's 1: at 16 spp
//      this costs 1% on the Cornell box (5.73e-4 -> 5.77e-4), 7% on
//      veach-mis and 3% on veach-bidir, and takes the filter from 1.68 s to
//      1.00 s at 256^2;
//  4.3 bandwidth selection: the regression runs at NL-means sensitivities
//      k = 0.5 and 1.0 (the paper's two) and 2.0 (`k_wide`: at 16 spp it
//      takes the Cornell box 2-3% lower, for 0.15 s of nfor's 0.8 s), and
//      per pixel the candidates are blended by the inverse
//      of their dual-buffer MSE estimates (3 x 3 box, to the 8th power: near
//      the paper's binary selection). Against a 7 x 7 box and the square, at
//      16 spp: veach-mis 1.62e-2 -> 1.30e-2, veach-bidir 0.0268 -> 0.0257,
//      the Cornell box unchanged (5.77e-4 -> 5.77e-4).
//  5.4 the second pass: the selected halves of the first pass guide a second
//      regression of themselves (each with weights from the other, larger
//      patches: the guide is far less noisy now), blended with the first
//      pass's output by the same error estimate. Measured at 16 spp (256 px
//      wide), second_pass=0 -> 1: Cornell 5.85e-4 -> 5.70e-4, veach-mis
//      1.61e-2 -> 1.51e-2, veach-bidir 0.0270 -> 0.0259, for 0.3-0.5 s more.
// The paper's NL-means filtering of the selection maps is replaced by the
// smoothing of the MSE estimates. Half A is filtered with weights from B and
// vice versa; the output is their mean. As the variance falls the NL-means weights of any real
// difference vanish, the window shrinks to the pixel and the output tends to
// the input: consistent.
// Defaults retuned once the candidates were chosen on relative estimates
// (16 spp, 256 px wide, two seeds; the Cornell box against our own 16384-spp
// render): ridge 1e-2 -> 3e-3, var_radius 3 -> 2, var_feature 0.03 -> 0.01
// took the Cornell box from 3.72e-4 and 3.94e-4 to 3.49e-4 and 3.78e-4,
// veach-mis from 6.55e-3 and 8.51e-3 to 4.76e-3 and 5.84e-3, veach-bidir
// from 0.0201 and 0.0200 to 0.0197 and 0.0200. Each alone helped less; patch 2
// helps the Cornell box alone and costs veach-bidir.
// Retuned again on six seeds of the Cornell box and four of veach-mis and
// veach-bidir (16 spp, 256 px wide), since seeds 3-6 measured 4.2e-4 to
// 4.8e-4 where the two tuning seeds gave 3.35e-4 and 3.60e-4: the feature
// prefilter's NL-means from radius 3, patch 3, k 1 to radius 5, patch 1,
// k 0.5 (`feature_*`), and second_patch 2 -> 3. Means over the seeds:
// Cornell 4.03e-4 -> 3.53e-4, veach-mis 5.50e-3 -> 4.56e-3, veach-bidir
// 0.0187 -> 0.0187. With noise-free features (from a 4096-spp render) the
// old filter gave 3.05e-4, 4.11e-4 and 4.02e-4 on seeds 1, 4 and 5; the new
// filter gives 3.11e-4, 4.06e-4 and 3.68e-4 with real ones. Then the second
// pass's window from radius 4, stride 2 to radius 6, stride 3
// (`second_radius`, `second_stride`: as many windows per pixel, each with
// twice the offsets): Cornell 3.53e-4 -> 3.45e-4 (fresh seeds 7-12: 4.30e-4
// -> 4.24e-4), veach-mis 4.56e-3 -> 4.54e-3, veach-bidir 0.0187 -> 0.0181;
// its cost was within the machine's noise in interleaved runs (0.98-1.12 s
// against 0.89-1.07 s). Radius 8, stride 4 gave 3.41e-4, 4.22e-4, 4.51e-3
// and 0.0178 for some 0.3-0.4 s more.
// Then the regularisation (`ridge` 3e-3 -> 1e-4, `feature_noise` 1): on the
// Cornell box 44% of the error away from the light's rows was bias, and the
// ridge shrank the coefficients of exact features that few pixels of a
// window carry (a wall's normal); a smaller ridge alone let the light's
// edge regress on its noisy albedo (Cornell 3.40e-4 -> 3.50e-4 at 3e-4),
// hence each feature's own variance on the diagonal. Means (16 spp):
// Cornell seeds 1-6 3.40e-4 -> 3.28e-4, 7-12 4.19e-4 -> 4.02e-4,
// veach-mis 4.56e-3 -> 4.44e-3, veach-bidir 0.0177 -> 0.0181. Ridge 3e-5
// and 1e-5 gave the Cornell box 3.24e-4 and 3.22e-4 (3.98e-4, 3.97e-4) but
// veach-bidir 0.0183 and 0.0184; feature_noise 1 with the old ridge gave
// the Cornell box 3.51e-4.
#pragma once

#include "reconstruct/filters/filter.h"

namespace kiln {

class NFORFilter final : public ReconstructionFilter {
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
            {"var_radius", 2, "radius of the variance smoothing for the NL-means weights"},
            {"var_feature", 0.01,
             "the variance smoothing weighs neighbours by exp(-d^2 / var_feature), d their "
             "feature distance at unit spread; 0: a plain box"},
            {"feature_radius", 5, "NL-means window radius of the feature prefilter (sec. 4.1)"},
            {"feature_patch", 1, "its patch radius"},
            {"feature_k", 0.5, "its sensitivity"},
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
  bool ownErrorEstimate(Plane& error, Plane& selection) override;
  // Fireflies on by default, k = 5: at 16 spp (256 px wide; fireflies=0, 3,
  // 5) veach-bidir 1.13, 0.0256, 0.0211; the Cornell box 4.86e-4, 4.68e-4,
  // 4.43e-4 (k = 3 also clamped the light's single samples in the row below
  // it); veach-mis 0.105, 7.24e-3, 7.29e-3.
  double defaultFireflies() const override { return 5; }

 private:
  Plane error_, choice_;  // the reported estimate before its last smoothing; the selection one
};

}  // namespace kiln
