#include "pipeline/film_state.h"

#include <cstdio>
#include <filesystem>

#include "render/core/error.h"

namespace kiln {

namespace {

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", (unsigned long long)v);
  return buf;
}

}  // namespace

std::string filmStatePath(const std::string& exr) {
  return exr + ".kfilm";
}

void writeFilmState(const Film& film, const CheckpointInfo& info, const std::string& exr,
                    RenderMetadata& meta) {
  meta.strings["state"] = hex(writeCheckpoint(film, info, filmStatePath(exr)));
}

void removeFilmState(const std::string& exr) {
  std::error_code ec;
  std::filesystem::remove(filmStatePath(exr), ec);
}

LoadedFilm loadFilm(const Image& img, const std::string& exr, bool requireExact) {
  const std::string state = filmStatePath(exr);
  LoadedFilm out;
  auto recorded = img.metadata.find("kiln:state");
  if (!std::filesystem::exists(state) || recorded == img.metadata.end()) {
    if (requireExact)
      throw Error(exr, 0,
                  recorded == img.metadata.end()
                      ? "has no exact state (no kiln:state attribute); only renders made with "
                        "--shard or --samples-from, and kiln merge's output, can be merged"
                      : "records an exact state, but " + state +
                            " is missing; keep each shard's .kfilm beside its EXR");
    out.film = filmFromImage(img, exr);
    return out;
  }
  Checkpoint c = readCheckpoint(state);
  if (hex(c.checksum) != recorded->second)
    throw Error(state, 0,
                "is not the state " + exr +
                    " was written with (their checksums differ); it is left from another "
                    "render: render the film again or restore the matching pair");
  if (c.film.width() != img.width || c.film.height() != img.height)
    throw Error(state, 0, "does not match the size of " + exr);
  out.film = std::move(c.film);
  out.info = c.info;
  out.exact = true;
  return out;
}

}  // namespace kiln
