// Image files: the Film as one multi-layer float EXR with
// DESIGN.md's channel names, a tone-mapped sRGB PNG, the per-sample deep EXR,
// and a reader that gives any image's channels by name.
#pragma once

#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "render/film/film.h"
#include "render/io/exr_file.h"

namespace kiln {

struct RenderMetadata {
  std::map<std::string, std::string> strings;  // written as "kiln:<key>" (or as is with ':')
  std::map<std::string, double> numbers;
};

struct Image;

// What a film's EXR holds (`--aovs`, process-wide). `Stages`, the default:
// the channels a later stage reads, which leaves out the rest's mean and
// halves (the colour's less the emission's; filmFromImage derives them when
// it continues a film). `All`: every AOV the film keeps.
enum class FilmAovs { Stages, All };
void setFilmAovs(FilmAovs aovs);
FilmAovs filmAovs();
// What a retiring film keeps of each pixel: its channels under the current
// `--aovs`, as writeFilmEXR writes them.
RecordFormat filmRecordFormat();

// Channels written after the film's: names, and values interleaved per pixel
// (names.size() floats each, row-major, the film's size).
struct ExtraChannels {
  std::vector<std::string> names;
  std::span<const float> values;
};
// Every writer here writes atomically: to a temporary name in the same
// folder, then renames, so a failure never leaves a partial file. Throws
// kiln::Error naming the path.
//
// The film's channels are made a band of rows at a time while the file is
// written: the whole image of floats is never held.
void writeFilmEXR(const Film& film, const std::string& path, const RenderMetadata& meta,
                  const std::vector<ExtraChannels>& extra = {});
// Any float image with named channels (interleaved), atomically.
void writeImageEXR(std::span<const float> data, int width, int height,
                   const std::vector<std::string>& channels, const std::string& path,
                   const RenderMetadata& meta);
// The same, its pixels made a band of rows at a time by `fill` (exr_file.h).
void writeImageEXR(const ExrRowFiller& fill, int width, int height,
                   const std::vector<std::string>& channels, const std::string& path,
                   const RenderMetadata& meta);
// Whether a channel of that name is one of the film's statistics, under
// either `--aovs`.
bool isFilmChannel(const std::string& name);
// Whether it is one that only `--aovs all` writes (the rest's mean and halves).
bool isDerivedFilmChannel(const std::string& name);
// The Film as the flat EXR would hold it (channels and metadata as strings).
Image filmToImage(const Film& film, const RenderMetadata& meta);
// The Film back from such an image, to continue rendering into it: needs every
// channel filmToImage writes (including sppHalfA/B and sppRejected) under
// either `--aovs`. M2 is
// rebuilt from the variance of the mean. Throws kiln::Error naming `path` and
// the missing channel or corrupt pixel.
Film filmFromImage(const Image& img, const std::string& path);
// Throws when adding up to `more` samples to some pixel would exceed the 2^24
// that a float channel counts exactly.
void checkSampleCounts(const Film& film, uint64_t more, const std::string& path);
// Mean radiance, clamped and sRGB-encoded to 8 bits; `exposure` in stops.
void writeFilmPNG(const Film& film, const std::string& path, float exposure = 0);
// An RGB float image (3 floats per pixel, row-major), tone-mapped the same way.
void writeRGBPNG(std::span<const float> rgb, int width, int height, const std::string& path,
                 float exposure = 0);
// Every stored sample as one deep sample (OpenEXR deep scanline). Channels:
// R G B, albedo.R/G/B, N.X/Y/Z, Z (distance), sampleIndex (uint).
void writeSamplesDeepEXR(const Film& film, const std::string& path, const RenderMetadata& meta);

struct Image {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  ImageValues data;  // interleaved, channels.size() per pixel
  std::map<std::string, std::string> metadata;

  int channel(const std::string& name) const;  // -1 when absent
  float at(int x, int y, int c) const {
    return data[(size_t(y) * width + x) * channels.size() + c];
  }
};

Image readImage(const std::string& path);
// Only the named channels the file has (a comparison's R, G, B of a film's
// sixty): an EXR's others are decoded with their blocks but never held.
Image readImageChannels(const std::string& path, const std::vector<std::string>& channels);

// Linear to sRGB-encoded, clamped to [0, 1]: the tone map of every PNG and of
// the PSNR/SSIM metrics.
double srgbEncode(double linear);
// A file of these bytes (CSV, JSON, SVG, a checkpoint), written atomically like
// the images.
void writeTextFile(const std::string& path, const std::string& text);
// The same, its bytes written by `body` onto the file as it makes them, for
// files too large to hold whole in memory (a large film's checkpoint).
void writeStreamFile(const std::string& path, const std::function<void(std::ostream&)>& body);

// Creates the output's folder check up front: throws when `path` cannot be
// written (missing folder, no permission), before any work is done.
void checkWritable(const std::string& path);

}  // namespace kiln
