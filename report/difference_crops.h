// The report's automatic crops: the windows where the compared images differ
// most from the reference, so a lost highlight or a smeared small light is
// shown enlarged without the user having to find it. Each image's per-pixel
// relative squared error, less the smallest of the images' errors at that
// pixel (what they all get wrong alike does not tell them apart), is divided
// by its own mean before the images are summed, so one very noisy input does
// not decide every crop: a window wins where some image is worse than the
// others, and worse than it is elsewhere.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/metrics/metrics.h"

namespace kiln::cli {

struct CropWindow {
  int x = 0, y = 0, w = 0, h = 0;
};

// Up to `count` non-overlapping square windows of side `side` (clamped to the
// image), best first; ties go to the window nearer the top left, so the
// choice is a pure function of the pixels. Windows with no error are not
// returned. The images must have the reference's size.
std::vector<CropWindow> largestDifferences(const RGBImage& reference,
                                           const std::vector<const RGBImage*>& images, int count,
                                           int side);

// The side the report uses for an image of this size: an eighth of its
// shorter edge, within [8, 64] pixels and never more than the edge itself.
int defaultCropSide(int width, int height);

}  // namespace kiln::cli
