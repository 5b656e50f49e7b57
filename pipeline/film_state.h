// The exact state beside a film's EXR (OUT.exr.kfilm, the checkpoint format):
// what shards and kiln merge write so that merged shards are bitwise one
// render, and what --accumulate reads, when present, to continue a film
// exactly. The EXR records the state's checksum (kiln:state), so a state left
// from another render of the same name is refused, not used.
#pragma once

#include <string>

#include "render/film/checkpoint.h"
#include "render/io/image_io.h"

namespace kiln {

std::string filmStatePath(const std::string& exr);

// Writes the state and records its checksum in `meta`, for the EXR written
// after it.
void writeFilmState(const Film& film, const CheckpointInfo& info, const std::string& exr,
                    RenderMetadata& meta);

// Removes a state an earlier render left beside `exr`.
void removeFilmState(const std::string& exr);

struct LoadedFilm {
  Film film;
  CheckpointInfo info;
  bool exact = false;  // read from the state, not rebuilt from the EXR's floats
};

// The film of `exr` (read as `img`): from its state when one lies beside it
// (which must be the one the EXR was written with), else from the floats.
// With `requireExact`, a missing state is an error saying what writes one.
LoadedFilm loadFilm(const Image& img, const std::string& exr, bool requireExact);

}  // namespace kiln
