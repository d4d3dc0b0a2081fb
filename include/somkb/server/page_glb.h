// SPDX-License-Identifier: BSD-3-Clause
//
// PageGlb: a binary glTF made lighter for the map page, which the server
// sends it instead of the file the KB names (that one stays downloadable as
// it is): an opaque PNG texture re-encoded as a JPEG (glTF 2.0 allows
// image/jpeg) at no more texels than the page draws, and the normals of
// textured or vertex-coloured primitives dropped (the page draws those
// unlit). The import's atlas: 4.4 MB of PNG the browser decoded in seconds on
// a loaded machine, a few hundred kB of JPEG instead.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "somkb/base/result.h"

namespace somkb::server {

struct PageGlbOptions {
  size_t max_texels = size_t{1} << 20;  // per texture; larger ones are scaled down, aspect kept
  int jpeg_quality = 85;
};

struct PageGlbStats {
  size_t images_reencoded = 0;  // PNGs now JPEGs
  size_t normals_dropped = 0;   // NORMAL accessors no primitive needs
};

// The lighter .glb, or an error naming what is wrong with `glb` (not a glTF
// 2.0 binary, a chunk or view out of bounds, a PNG that does not decode) or
// why it is left as it is (extensions this rewrite does not know).
Result<std::string> PageGlb(std::string_view glb,
                            const PageGlbOptions& options = {},
                            PageGlbStats* stats = nullptr);

}  // namespace somkb::server
