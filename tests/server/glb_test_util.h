// SPDX-License-Identifier: BSD-3-Clause
//
// Small binary glTF files for the page .glb tests: a textured quad with
// normals whose atlas is a PNG made by libpng, and a reader of a .glb's JSON
// and buffer views to check what came back.
#pragma once

#include <png.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace somkb::server::glb_test {

// An 8-bit RGB(A) PNG of w x h: a gradient (red along x, green along y),
// alpha 255 except, with `translucent`, the first texel.
inline std::string Png(int w, int h, bool alpha = false, bool translucent = false) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(w);
  img.height = static_cast<png_uint_32>(h);
  img.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
  const int n = alpha ? 4 : 3;
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * n);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &px[(static_cast<size_t>(y) * w + x) * n];
      p[0] = static_cast<uint8_t>(x * 255 / std::max(1, w - 1));
      p[1] = static_cast<uint8_t>(y * 255 / std::max(1, h - 1));
      p[2] = 128;
      if (alpha) p[3] = translucent && x == 0 && y == 0 ? 10 : 255;
    }
  png_alloc_size_t size = 0;
  png_image_write_to_memory(&img, nullptr, &size, 0, px.data(), 0, nullptr);
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&img, out.data(), &size, 0, px.data(), 0, nullptr)) return {};
  out.resize(size);
  return out;
}

inline void PutU32(std::string* s, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  s->append(b, 4);
}

// A .glb of one quad (POSITION, NORMAL, TEXCOORD_0, indices) whose material's
// base colour is `image` (mime type `mime`); `extra` is merged into its JSON.
inline std::string QuadGlb(const std::string& image,
                           const std::string& mime = "image/png",
                           const nlohmann::json& extra = nlohmann::json::object()) {
  const float pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const float nrm[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const float uv[] = {0, 1, 1, 1, 1, 0, 0, 0};
  const uint16_t idx[] = {0, 1, 2, 0, 2, 3};
  std::vector<std::string> parts = {std::string(reinterpret_cast<const char*>(pos), sizeof pos),
                                    std::string(reinterpret_cast<const char*>(nrm), sizeof nrm),
                                    std::string(reinterpret_cast<const char*>(uv), sizeof uv),
                                    std::string(reinterpret_cast<const char*>(idx), sizeof idx),
                                    image};
  std::string bin;
  nlohmann::json views = nlohmann::json::array();
  for (const std::string& p : parts) {
    views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", p.size()}});
    bin += p;
    bin.resize((bin.size() + 3) & ~size_t{3}, '\0');
  }
  nlohmann::json j = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
            {"indices", 3},
            {"material", 0}}}}}}},
      {"materials",
       {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}, {"doubleSided", true}}}},
      {"textures", {{{"source", 0}}}},
      {"images", {{{"bufferView", 4}, {"mimeType", mime}}}},
      {"buffers", {{{"byteLength", bin.size()}}}},
      {"bufferViews", views},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
        {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}}};
  j.merge_patch(extra);
  std::string text = j.dump();
  text.resize((text.size() + 3) & ~size_t{3}, ' ');
  std::string out = "glTF";
  PutU32(&out, 2);
  PutU32(&out, static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  PutU32(&out, static_cast<uint32_t>(text.size()));
  out += "JSON";
  out += text;
  PutU32(&out, static_cast<uint32_t>(bin.size()));
  out.append("BIN\0", 4);
  out += bin;
  return out;
}

// A .glb's JSON and binary chunk (empty on a malformed file).
struct Glb {
  nlohmann::json json;
  std::string bin;
  std::string View(size_t v) const {
    const auto& bv = json["bufferViews"][v];
    return bin.substr(bv.value("byteOffset", size_t{0}), bv["byteLength"].get<size_t>());
  }
};
inline Glb ReadGlb(const std::string& glb) {
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  Glb g;
  if (glb.size() < 20 || glb.compare(0, 4, "glTF") != 0 || u32(8) != glb.size()) return g;
  const uint32_t jlen = u32(12);
  g.json = nlohmann::json::parse(glb.substr(20, jlen));
  if (20 + jlen + 8 <= glb.size()) g.bin = glb.substr(20 + jlen + 8, u32(20 + jlen));
  return g;
}

// A JPEG's width and height from its start-of-frame marker ({0, 0} if none).
inline std::pair<int, int> JpegSize(const std::string& b) {
  auto be = [&](size_t i) {
    return (static_cast<unsigned char>(b[i]) << 8) | static_cast<unsigned char>(b[i + 1]);
  };
  if (b.size() < 4 || static_cast<unsigned char>(b[0]) != 0xff ||
      static_cast<unsigned char>(b[1]) != 0xd8)
    return {0, 0};
  for (size_t i = 2; i + 9 < b.size() && static_cast<unsigned char>(b[i]) == 0xff;) {
    const unsigned m = static_cast<unsigned char>(b[i + 1]);
    if (m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc)
      return {be(i + 7), be(i + 5)};
    i += 2 + be(i + 2);
  }
  return {0, 0};
}

}  // namespace somkb::server::glb_test
