// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/page_glb.h"

#include <jpeglib.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

namespace somkb::server {
namespace {

using nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr uint32_t kBinChunk = 0x004E4942;   // "BIN\0"

uint32_t U32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
void PutU32(std::string* out, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out->append(b, 4);
}

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // 3 bytes a texel, rows top to bottom
};

// The PNG's texels as RGB; false in *opaque when any texel is not fully opaque
// (a JPEG has no alpha: such a texture stays a PNG).
Result<Image> DecodePng(std::string_view data, bool* opaque) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, data.data(), data.size()))
    return CorruptionError(std::string("the PNG texture does not decode (") + png.message + ")");
  const bool alpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  png.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
  std::vector<uint8_t> px(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, px.data(), 0, nullptr))
    return CorruptionError(std::string("the PNG texture does not decode (") + png.message + ")");
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  *opaque = true;
  if (!alpha) {
    img.rgb = std::move(px);
    return img;
  }
  img.rgb.resize(size_t{png.width} * png.height * 3);
  for (size_t i = 0, n = size_t{png.width} * png.height; i < n; ++i) {
    std::memcpy(&img.rgb[i * 3], &px[i * 4], 3);
    if (px[i * 4 + 3] != 255) *opaque = false;
  }
  return img;
}

// Area-averaged to at most max_texels, the aspect kept: every source texel
// counts once (the bounds of the blocks are whole texels).
Image Fit(Image src, size_t max_texels) {
  const double texels = double(src.width) * src.height;
  if (texels <= double(max_texels)) return src;
  const double k = std::sqrt(double(max_texels) / texels);
  Image out;
  out.width = std::max(1, int(src.width * k));
  out.height = std::max(1, int(src.height * k));
  out.rgb.resize(size_t(out.width) * out.height * 3);
  std::vector<int> x0(out.width + 1);
  for (int x = 0; x <= out.width; ++x) x0[x] = int(int64_t(x) * src.width / out.width);
  std::vector<uint32_t> sum(size_t(out.width) * 3);
  for (int y = 0; y < out.height; ++y) {
    const int ya = int(int64_t(y) * src.height / out.height);
    const int yb = int(int64_t(y + 1) * src.height / out.height);
    std::fill(sum.begin(), sum.end(), 0u);
    for (int sy = ya; sy < yb; ++sy) {
      const uint8_t* row = &src.rgb[size_t(sy) * src.width * 3];
      for (int x = 0; x < out.width; ++x)
        for (int sx = x0[x]; sx < x0[x + 1]; ++sx)
          for (int c = 0; c < 3; ++c) sum[x * 3 + c] += row[sx * 3 + c];
    }
    for (int x = 0; x < out.width; ++x) {
      const uint32_t n = uint32_t(yb - ya) * uint32_t(x0[x + 1] - x0[x]);
      for (int c = 0; c < 3; ++c)
        out.rgb[(size_t(y) * out.width + x) * 3 + c] = uint8_t((sum[x * 3 + c] + n / 2) / n);
    }
  }
  return out;
}

// libjpeg reports errors by calling error_exit, which by default exits the
// process: here it jumps back to the encoder.
struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};
void JpegFail(j_common_ptr c) { std::longjmp(reinterpret_cast<JpegError*>(c->err)->jump, 1); }

// No C++ object with a destructor lives across the setjmp.
bool EncodeJpegRaw(const Image* img, int quality, unsigned char** out, unsigned long* size) {
  jpeg_compress_struct c;
  JpegError err;
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegFail;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&c);
    return false;
  }
  jpeg_create_compress(&c);
  jpeg_mem_dest(&c, out, size);
  c.image_width = static_cast<JDIMENSION>(img->width);
  c.image_height = static_cast<JDIMENSION>(img->height);
  c.input_components = 3;
  c.in_color_space = JCS_RGB;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, quality, TRUE);
  jpeg_start_compress(&c, TRUE);
  while (c.next_scanline < c.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(&img->rgb[size_t(c.next_scanline) * img->width * 3]);
    jpeg_write_scanlines(&c, &row, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  return true;
}

Result<std::string> EncodeJpeg(const Image& img, int quality) {
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  const bool ok = EncodeJpegRaw(&img, quality, &buf, &size);
  std::string out;
  if (ok && buf != nullptr) out.assign(reinterpret_cast<const char*>(buf), size);
  std::free(buf);
  if (!ok || out.empty()) return InternalError("libjpeg could not encode the texture");
  return out;
}

// The indices of the materials that the page draws unlit (a base colour texture).
std::set<size_t> TexturedMaterials(const json& gltf) {
  std::set<size_t> out;
  if (!gltf.contains("materials")) return out;
  const json& mats = gltf["materials"];
  for (size_t i = 0; i < mats.size(); ++i) {
    const json& m = mats[i];
    if (m.contains("pbrMetallicRoughness") &&
        m["pbrMetallicRoughness"].contains("baseColorTexture") && !m.contains("normalTexture"))
      out.insert(i);
  }
  return out;
}

Result<std::string> Lighten(std::string_view glb,
                            const PageGlbOptions& options,
                            PageGlbStats* stats) {
  if (glb.size() < 20 || U32(glb.data()) != kGlbMagic || U32(glb.data() + 4) != 2)
    return InvalidArgumentError("not a glTF 2.0 binary (.glb): its header is not 'glTF' version 2");
  const size_t total = std::min<size_t>(U32(glb.data() + 8), glb.size());
  std::string_view json_text, bin;
  for (size_t at = 12; at + 8 <= total;) {
    const size_t len = U32(glb.data() + at), type = U32(glb.data() + at + 4);
    if (len > total - at - 8)
      return CorruptionError("the .glb's chunk at byte " + std::to_string(at) +
                             " runs past the file's end: the file is truncated");
    std::string_view body = glb.substr(at + 8, len);
    if (type == kJsonChunk && json_text.empty()) json_text = body;
    if (type == kBinChunk && bin.empty()) bin = body;
    at += 8 + ((len + 3) & ~size_t{3});
  }
  if (json_text.empty()) return CorruptionError("the .glb has no JSON chunk");
  json gltf = json::parse(json_text, nullptr, false);
  if (gltf.is_discarded() || !gltf.is_object())
    return CorruptionError("the .glb's JSON chunk is not a JSON object");
  // Extensions may point at buffer views or accessors in ways this rewrite
  // does not follow; such a file is served as it is.
  if (gltf.contains("extensionsUsed") && !gltf["extensionsUsed"].empty())
    return FailedPreconditionError("the .glb uses extensions (" + gltf["extensionsUsed"].dump() +
                                   "): left as it is");
  json& views = gltf["bufferViews"];
  json& accessors = gltf["accessors"];
  if (!views.is_array()) views = json::array();
  if (!accessors.is_array()) accessors = json::array();
  auto view_of = [&](size_t v) -> Result<std::string_view> {
    const json& bv = views[v];
    const size_t off = bv.value("byteOffset", size_t{0}), len = bv.value("byteLength", size_t{0});
    if (bv.value("buffer", 0) != 0 || bv.contains("uri"))
      return FailedPreconditionError("buffer view " + std::to_string(v) +
                                     " is not in the .glb's own buffer");
    if (off > bin.size() || len > bin.size() - off)
      return CorruptionError("buffer view " + std::to_string(v) + " (bytes " + std::to_string(off) +
                             "+" + std::to_string(len) + ") runs past the .glb's binary chunk (" +
                             std::to_string(bin.size()) + " bytes)");
    return bin.substr(off, len);
  };

  // Normals no primitive draws with: those of textured or vertex-coloured
  // primitives, when nothing else (another primitive, a morph target, a
  // skin, an animation) refers to them.
  std::set<size_t> drop;
  const std::set<size_t> textured = TexturedMaterials(gltf);
  std::set<size_t> still_used;
  if (!gltf.contains("skins") && !gltf.contains("animations") && gltf.contains("meshes")) {
    for (const json& mesh : gltf["meshes"]) {
      for (const json& p : mesh.value("primitives", json::array())) {
        const json& attrs = p.value("attributes", json::object());
        const bool unlit = attrs.contains("COLOR_0") ||
                           (p.contains("material") && textured.count(p["material"].get<size_t>()));
        for (auto it = attrs.begin(); it != attrs.end(); ++it) {
          if (!it.value().is_number_unsigned()) continue;
          const size_t a = it.value().get<size_t>();
          if (it.key() == "NORMAL" && unlit && !p.contains("targets"))
            drop.insert(a);
          else
            still_used.insert(a);
        }
        if (p.contains("indices")) still_used.insert(p["indices"].get<size_t>());
        for (const json& t : p.value("targets", json::array()))
          for (auto it = t.begin(); it != t.end(); ++it)
            still_used.insert(it.value().get<size_t>());
      }
    }
  }
  for (size_t a : still_used) drop.erase(a);
  for (size_t a : drop)
    if (a >= accessors.size())
      return CorruptionError("a primitive names accessor " + std::to_string(a) + " of " +
                             std::to_string(accessors.size()));
  std::vector<long> accessor_map(accessors.size(), -1);
  json new_accessors = json::array();
  for (size_t a = 0; a < accessors.size(); ++a) {
    if (drop.count(a)) continue;
    accessor_map[a] = static_cast<long>(new_accessors.size());
    new_accessors.push_back(accessors[a]);
  }
  stats->normals_dropped = drop.size();
  // An index out of range stays as it is: the page's loader reports it as it would the file's.
  auto remap = [&](json& ref) {
    const size_t i = ref.get<size_t>();
    if (i < accessor_map.size()) ref = accessor_map[i];
  };
  if (gltf.contains("meshes")) {
    for (json& mesh : gltf["meshes"]) {
      if (!mesh.contains("primitives")) continue;
      for (json& p : mesh["primitives"]) {
        if (p.contains("attributes")) {
          json& attrs = p["attributes"];
          for (auto it = attrs.begin(); it != attrs.end();) {
            if (it.value().is_number_unsigned() && drop.count(it.value().get<size_t>())) {
              it = attrs.erase(it);
            } else {
              if (it.value().is_number_unsigned()) remap(it.value());
              ++it;
            }
          }
        }
        if (p.contains("indices")) remap(p["indices"]);
        if (p.contains("targets"))
          for (json& t : p["targets"])
            for (auto it = t.begin(); it != t.end(); ++it) remap(it.value());
      }
    }
  }
  // With skins or animations nothing was dropped: their accessors keep their numbers.
  accessors = std::move(new_accessors);

  // The buffer views still referred to, in their order, and what each holds
  // now (a re-encoded image or its old bytes).
  std::vector<bool> used(views.size(), false);
  auto use = [&](const json& v) -> Status {
    if (!v.is_number_unsigned() || v.get<size_t>() >= views.size())
      return CorruptionError("a buffer view reference " + v.dump() + " is not one of the " +
                             std::to_string(views.size()) + " views");
    used[v.get<size_t>()] = true;
    return Status::Ok();
  };
  for (const json& a : accessors) {
    if (a.contains("bufferView")) SOMKB_RETURN_IF_ERROR(use(a["bufferView"]));
    if (a.contains("sparse")) {
      SOMKB_RETURN_IF_ERROR(use(a.at("sparse").at("indices").at("bufferView")));
      SOMKB_RETURN_IF_ERROR(use(a.at("sparse").at("values").at("bufferView")));
    }
  }
  std::map<size_t, std::string> replaced;  // view -> new bytes
  if (gltf.contains("images")) {
    for (json& im : gltf["images"]) {
      if (!im.contains("bufferView")) continue;
      SOMKB_RETURN_IF_ERROR(use(im["bufferView"]));
      const size_t v = im["bufferView"].get<size_t>();
      if (replaced.count(v)) {  // another image of the same bytes, re-encoded already
        im["mimeType"] = "image/jpeg";
        continue;
      }
      if (im.value("mimeType", "") != "image/png") continue;
      SOMKB_ASSIGN_OR_RETURN(std::string_view png, view_of(v));
      bool opaque = false;
      SOMKB_ASSIGN_OR_RETURN(Image img, DecodePng(png, &opaque));
      if (!opaque) continue;
      SOMKB_ASSIGN_OR_RETURN(std::string jpeg,
                             EncodeJpeg(Fit(std::move(img), options.max_texels),
                                        std::clamp(options.jpeg_quality, 1, 100)));
      replaced[v] = std::move(jpeg);
      im["mimeType"] = "image/jpeg";
      ++stats->images_reencoded;
    }
  }

  std::string new_bin;
  std::vector<long> view_map(views.size(), -1);
  json new_views = json::array();
  for (size_t v = 0; v < views.size(); ++v) {
    if (!used[v]) continue;
    json bv = views[v];
    std::string_view bytes;
    if (auto r = replaced.find(v); r != replaced.end()) {
      bytes = r->second;
    } else {
      SOMKB_ASSIGN_OR_RETURN(bytes, view_of(v));
    }
    // 4-byte aligned: every accessor's offset within its view stays aligned.
    new_bin.resize((new_bin.size() + 3) & ~size_t{3}, '\0');
    bv["byteOffset"] = new_bin.size();
    bv["byteLength"] = bytes.size();
    new_bin.append(bytes);
    view_map[v] = static_cast<long>(new_views.size());
    new_views.push_back(std::move(bv));
  }
  new_bin.resize((new_bin.size() + 3) & ~size_t{3}, '\0');
  auto remap_view = [&](json& ref) { ref = view_map[ref.get<size_t>()]; };
  for (json& a : accessors) {
    if (a.contains("bufferView")) remap_view(a["bufferView"]);
    if (a.contains("sparse")) {
      remap_view(a["sparse"]["indices"]["bufferView"]);
      remap_view(a["sparse"]["values"]["bufferView"]);
    }
  }
  if (gltf.contains("images"))
    for (json& im : gltf["images"])
      if (im.contains("bufferView")) remap_view(im["bufferView"]);
  views = std::move(new_views);
  if (gltf.contains("buffers") && !gltf["buffers"].empty()) {
    gltf["buffers"][0]["byteLength"] = new_bin.size();
  } else if (!new_bin.empty()) {
    return CorruptionError("the .glb's buffer views have no buffer to be in");
  }
  if (views.empty()) gltf.erase("bufferViews");
  if (accessors.empty()) gltf.erase("accessors");

  std::string text = gltf.dump();
  text.resize((text.size() + 3) & ~size_t{3}, ' ');
  std::string out;
  out.reserve(12 + 8 + text.size() + 8 + new_bin.size());
  out.append("glTF", 4);
  PutU32(&out, 2);
  PutU32(&out,
         static_cast<uint32_t>(12 + 8 + text.size() + (new_bin.empty() ? 0 : 8 + new_bin.size())));
  PutU32(&out, static_cast<uint32_t>(text.size()));
  PutU32(&out, kJsonChunk);
  out.append(text);
  if (!new_bin.empty()) {
    PutU32(&out, static_cast<uint32_t>(new_bin.size()));
    PutU32(&out, kBinChunk);
    out.append(new_bin);
  }
  return out;
}

}  // namespace

Result<std::string> PageGlb(std::string_view glb,
                            const PageGlbOptions& options,
                            PageGlbStats* stats) {
  PageGlbStats local;
  if (stats == nullptr) stats = &local;
  *stats = {};
  try {
    return Lighten(glb, options, stats);
  } catch (const json::exception& e) {
    // A field of the wrong type (a string where an index should be, ...).
    return CorruptionError(std::string("the .glb's JSON is not valid glTF: ") + e.what());
  }
}

}  // namespace somkb::server
