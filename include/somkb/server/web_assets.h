// SPDX-License-Identifier: BSD-3-Clause
//
// The map page's files (tools/web/page and three.js from tools/web/node_modules),
// embedded into the binary at build time so that nothing is fetched at run time.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace somkb::server {

struct WebAsset {
  std::string_view path;  // URL path, e.g. "/" or "/assets/three.module.min.js"
  std::string_view content_type;
  std::string_view data;
};

// Every embedded file; empty when built with -DSOMKB_WITH_WEB_PAGE=OFF.
std::span<const WebAsset> WebAssets();

}  // namespace somkb::server
