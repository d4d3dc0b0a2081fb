// SPDX-License-Identifier: BSD-3-Clause
//
// The page's lighter .glb (page_glb.h): the PNG atlas as a JPEG no larger
// than asked, the unlit primitives' normals gone, the rest byte for byte;
// what cannot be a JPEG stays as it was; bad files are errors that say what
// is wrong; the result passes the Khronos validator.
#include "somkb/server/page_glb.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "server/glb_test_util.h"
#include "server/test_util.h"

namespace somkb::server {
namespace {

using glb_test::JpegSize;
using glb_test::Png;
using glb_test::QuadGlb;
using glb_test::ReadGlb;

TEST(PageGlbTest, TheAtlasBecomesAFittedJpegAndTheNormalsGo) {
  const std::string png = Png(64, 48);
  const std::string in = QuadGlb(png);
  PageGlbOptions o;
  o.max_texels = 1000;
  PageGlbStats stats;
  auto out = PageGlb(in, o, &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(stats.images_reencoded, 1u);
  EXPECT_EQ(stats.normals_dropped, 1u);
  const auto before = ReadGlb(in), after = ReadGlb(*out);
  ASSERT_TRUE(after.json.is_object()) << "not a well-formed .glb";
  EXPECT_EQ(after.json["buffers"][0]["byteLength"], after.bin.size());
  const auto& im = after.json["images"][0];
  EXPECT_EQ(im["mimeType"], "image/jpeg");
  // 64x48 into 1000 texels, the aspect kept: 36x27.
  EXPECT_EQ(JpegSize(after.View(im["bufferView"])), std::make_pair(36, 27));
  const auto& attrs = after.json["meshes"][0]["primitives"][0]["attributes"];
  EXPECT_FALSE(attrs.contains("NORMAL")) << attrs.dump();
  ASSERT_EQ(after.json["accessors"].size(), 3u);
  // Positions, texture coordinates and indices as they were.
  auto data = [](const glb_test::Glb& g, size_t accessor) {
    return g.View(g.json["accessors"][accessor]["bufferView"]);
  };
  const auto& prim = after.json["meshes"][0]["primitives"][0];
  EXPECT_EQ(data(after, attrs["POSITION"]), data(before, 0));
  EXPECT_EQ(data(after, attrs["TEXCOORD_0"]), data(before, 2));
  EXPECT_EQ(data(after, prim["indices"]), data(before, 3));
  EXPECT_EQ(after.json["accessors"][attrs["POSITION"].get<size_t>()]["max"],
            nlohmann::json({1, 1, 0}));
  for (const auto& bv : after.json["bufferViews"])
    EXPECT_EQ(bv["byteOffset"].get<size_t>() % 4, 0u);

  // A texture within the budget keeps its size.
  o.max_texels = 1u << 20;
  out = PageGlb(in, o, &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  const auto same = ReadGlb(*out);
  EXPECT_EQ(JpegSize(same.View(same.json["images"][0]["bufferView"])), std::make_pair(64, 48));
}

TEST(PageGlbTest, WhatAJpegCannotHoldStaysAsItWas) {
  // Translucent texels: the PNG stays (the normals still go).
  const std::string png = Png(8, 8, /*alpha=*/true, /*translucent=*/true);
  PageGlbStats stats;
  auto out = PageGlb(QuadGlb(png), {}, &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(stats.images_reencoded, 0u);
  EXPECT_EQ(stats.normals_dropped, 1u);
  auto g = ReadGlb(*out);
  EXPECT_EQ(g.json["images"][0]["mimeType"], "image/png");
  EXPECT_EQ(g.View(g.json["images"][0]["bufferView"]), png);
  // An RGBA PNG that is opaque throughout is a JPEG.
  out = PageGlb(QuadGlb(Png(8, 8, true, false)), {}, &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(stats.images_reencoded, 1u);
  // A JPEG already: left alone.
  const std::string jpeg_glb = QuadGlb("\xff\xd8\xff\xd9", "image/jpeg");
  out = PageGlb(jpeg_glb, {}, &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(stats.images_reencoded, 0u);
  g = ReadGlb(*out);
  EXPECT_EQ(g.View(g.json["images"][0]["bufferView"]), std::string("\xff\xd8\xff\xd9"));
  // A lit primitive (no texture, no colours) keeps its normals.
  out = PageGlb(QuadGlb(Png(4, 4), "image/png", {{"materials", {nlohmann::json::object()}}}), {},
                &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(stats.normals_dropped, 0u);
  EXPECT_TRUE(ReadGlb(*out).json["meshes"][0]["primitives"][0]["attributes"].contains("NORMAL"));
}

TEST(PageGlbTest, BadFilesAreErrorsThatSayWhatIsWrong) {
  auto r = PageGlb("ply\nformat ascii 1.0\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("glTF 2.0"), std::string::npos) << r.status();
  const std::string good = QuadGlb(Png(16, 16));
  r = PageGlb(std::string_view(good).substr(0, good.size() / 2 + 7));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("runs past"), std::string::npos) << r.status();
  r = PageGlb(QuadGlb("not a png at all"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("PNG"), std::string::npos) << r.status();
  r = PageGlb(
      QuadGlb(Png(4, 4), "image/png", {{"extensionsUsed", {"KHR_draco_mesh_compression"}}}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("KHR_draco"), std::string::npos) << r.status();
  r = PageGlb(
      QuadGlb(Png(4, 4), "image/png", {{"meshes", {{{"primitives", {{{"material", "x"}}}}}}}}));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not valid glTF"), std::string::npos) << r.status();
  r = PageGlb(QuadGlb(Png(4, 4), "image/png", {{"images", {{{"bufferView", 9}}}}}));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("buffer view"), std::string::npos) << r.status();
}

TEST(PageGlbTest, PassesTheKhronosValidator) {
  const std::filesystem::path script =
      std::filesystem::path(SOMKB_SOURCE_DIR) / "tools/node/validate_gltf.js";
  const std::filesystem::path module =
      std::filesystem::path(SOMKB_SOURCE_DIR) / "tools/node/node_modules/gltf-validator";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "node is not installed (tools/bootstrap installs it with npm)";
  if (!std::filesystem::exists(module))
    GTEST_SKIP()
        << "gltf-validator is not installed: run tools/bootstrap (npm install in tools/node)";
  testing::TempDir dir;
  PageGlbOptions o;
  o.max_texels = 500;
  auto out = PageGlb(QuadGlb(Png(40, 30)), o);
  ASSERT_TRUE(out.ok()) << out.status();
  const std::string file = dir.Sub("page.glb"), log = dir.Sub("validator.txt");
  std::ofstream(file, std::ios::binary) << *out;
  const int rc =
      std::system(("node " + script.string() + " " + file + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << report;
  EXPECT_NE(report.find("errors 0"), std::string::npos) << report;
}

}  // namespace
}  // namespace somkb::server
