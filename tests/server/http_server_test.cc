// SPDX-License-Identifier: BSD-3-Clause
//
// The HTTP face of `somkb serve --http` without a browser: the objects and
// map JSON on the demo kitchen (data/kitchen.ttl), asks streamed as the
// socket protocol's JSON lines with its limits and error codes, read-only
// asks, the token, the loopback default and the cross-site checks.
#include "somkb/server/http_server.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include "server/glb_test_util.h"
#include "server/test_util.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/web_assets.h"

// After Eigen (through the KB): httplib includes <resolv.h>, whose `_res`
// macro breaks Eigen's product kernels, which name a parameter so.
#include <httplib.h>  // NOLINT(build/include_order)

namespace somkb::server {
namespace {

using nlohmann::json;
using testing::TempDir;
using Clock = std::chrono::steady_clock;

constexpr const char* kKr = "http://knowrob.org/kb/knowrob.owl#";

std::string Kr(const std::string& local) { return kKr + local; }

std::vector<json> Lines(const std::string& body) {
  std::vector<json> out;
  std::istringstream in(body);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto kb = reason::KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    kb_ = std::move(kb).value();
    auto loaded = kb_->Load(std::string(SOMKB_SOURCE_DIR) + "/data/kitchen.ttl");
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    backend_ = std::make_unique<KbBackend>(kb_.get());
  }

  void StartServer(HttpOptions o = {}) {
    auto s = HttpServer::Start(backend_.get(), std::move(o));
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(s).value();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(30, 0);
  }

  httplib::Result PostAsk(const json& body) {
    return client_->Post("/api/ask", body.dump(), "application/json");
  }

  json Objects(const std::string& query = "") {
    auto r = client_->Get(("/api/objects" + query).c_str());
    EXPECT_TRUE(r);
    if (!r) return json();
    EXPECT_EQ(r->status, 200) << r->body;
    return json::parse(r->body);
  }

  static const json* Find(const json& objects, const std::string& iri) {
    for (const auto& o : objects)
      if (o["iri"] == iri) return &o;
    return nullptr;
  }

  std::unique_ptr<reason::KnowledgeBase> kb_;
  std::unique_ptr<KbBackend> backend_;
  std::unique_ptr<HttpServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(HttpServerTest, ObjectsHaveClassLabelBoxPosePartsJointTrajectory) {
  StartServer();
  json objects = Objects();
  ASSERT_TRUE(objects.is_array());
  ASSERT_GT(objects.size(), 20u);
  for (const auto& o : objects) {
    for (const char* key : {"iri", "class", "label", "box", "pose", "parts", "joint", "trajectory"})
      EXPECT_TRUE(o.contains(key)) << key << " missing from " << o.dump();
  }
  const json* cup = Find(objects, Kr("Cup67"));
  ASSERT_NE(cup, nullptr);
  EXPECT_EQ((*cup)["class"], Kr("Cup"));
  EXPECT_EQ((*cup)["label"], "cup 67");
  ASSERT_TRUE((*cup)["box"].is_object());
  EXPECT_NEAR((*cup)["box"]["size"][0].get<double>(), 0.08, 1e-6);
  EXPECT_NEAR((*cup)["box"]["size"][2].get<double>(), 0.1, 1e-6);
  ASSERT_EQ((*cup)["pose"].size(), 16u);
  EXPECT_NEAR((*cup)["pose"][11].get<double>(), 0.1, 1e-6);  // the latest perception

  const json* cupboard = Find(objects, Kr("Cupboard1"));
  ASSERT_NE(cupboard, nullptr);
  EXPECT_NE(std::find((*cupboard)["parts"].begin(), (*cupboard)["parts"].end(), Kr("Door1")),
            (*cupboard)["parts"].end());
  EXPECT_EQ((*cupboard)["trajectory"].size(), 7u);

  const json* door = Find(objects, Kr("Door1"));
  ASSERT_NE(door, nullptr);
  ASSERT_TRUE((*door)["joint"].is_object()) << door->dump();
  EXPECT_EQ((*door)["joint"]["iri"], Kr("Hinge1"));
  EXPECT_EQ((*door)["joint"]["type"], "hinged");
  EXPECT_EQ((*door)["joint"]["parent"], Kr("Cupboard1"));
  EXPECT_EQ((*door)["joint"]["axis"], json::array({0.0, 0.0, 1.0}));
  EXPECT_NEAR((*door)["joint"]["max"].get<double>(), 1.5707963, 1e-6);
  EXPECT_TRUE((*door)["joint"]["origin"].is_array());

  const json* drawer = Find(objects, Kr("Drawer1"));
  ASSERT_NE(drawer, nullptr);
  ASSERT_TRUE((*drawer)["joint"].is_object()) << drawer->dump();
  EXPECT_EQ((*drawer)["joint"]["type"], "prismatic");
  EXPECT_EQ((*drawer)["joint"]["axis"], json::array({1.0, 0.0, 0.0}));
  EXPECT_EQ((*drawer)["trajectory"].size(), 4u);
  EXPECT_EQ((*drawer)["trajectory"][0].size(), 3u);
}

TEST_F(HttpServerTest, ObjectsAtATimeReplayThePerceptions) {
  StartServer();
  // Cup67 was seen at z 0.95 from 1700000000 and at z 0.1 from 1700000600.
  const json* cup = nullptr;
  json before = Objects("?time=1699999999");
  cup = Find(before, Kr("Cup67"));
  ASSERT_NE(cup, nullptr);
  EXPECT_TRUE((*cup)["pose"].is_null()) << "not perceived yet: " << cup->dump();
  json early = Objects("?time=1700000300");
  cup = Find(early, Kr("Cup67"));
  ASSERT_NE(cup, nullptr);
  EXPECT_NEAR((*cup)["pose"][11].get<double>(), 0.95, 1e-6);
  json late = Objects("?time=1700000600");
  cup = Find(late, Kr("Cup67"));
  ASSERT_NE(cup, nullptr);
  EXPECT_NEAR((*cup)["pose"][11].get<double>(), 0.1, 1e-6);

  auto bad = client_->Get("/api/objects?time=yesterday");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(json::parse(bad->body)["error"]["code"], "bad_field");
}

TEST_F(HttpServerTest, MapSummaryAndTheFilesTheKbNames) {
  TempDir dir;
  const std::string ply = dir.Sub("cloud.ply");
  {
    std::ofstream out(ply);
    out << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n0 0 0\n";
  }
  StartServer();
  auto r = client_->Get("/api/map");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  json map = json::parse(r->body);
  ASSERT_EQ(map["maps"].size(), 1u);
  EXPECT_EQ(map["maps"][0]["iri"], Kr("DemoKitchenMap"));
  EXPECT_EQ(map["maps"][0]["label"], "demo kitchen");
  EXPECT_TRUE(map["files"].empty());
  EXPECT_EQ(map["views"], json::array());  // the hand-written map has no capture
  ASSERT_GE(map["times"].size(), 2u);
  EXPECT_EQ(map["times"][0], 1700000000.0);
  EXPECT_NE(std::find(map["times"].begin(), map["times"].end(), json(1700000600.0)),
            map["times"].end());

  // The merged cloud as `somkb import` records it; a .pcd the page cannot draw is left out.
  ASSERT_TRUE(
      kb_->Tell(std::vector<reason::Triple>{
                    {store::Term::Iri(Kr("DemoKitchenMap")), store::Term::Iri(Kr("linkToMapFile")),
                     store::Term::Literal(ply)},
                    {store::Term::Iri(Kr("DemoKitchenMap")), store::Term::Iri(Kr("linkToMapFile")),
                     store::Term::Literal(dir.Sub("cloud.pcd"))}})
          .ok());
  r = client_->Get("/api/map");
  ASSERT_TRUE(r);
  map = json::parse(r->body);
  ASSERT_EQ(map["files"].size(), 1u) << map.dump();
  EXPECT_EQ(map["files"][0]["kind"], "cloud");
  EXPECT_EQ(map["files"][0]["name"], "cloud.ply");
  auto f = client_->Get(map["files"][0]["url"].get<std::string>().c_str());
  ASSERT_TRUE(f);
  EXPECT_EQ(f->status, 200);
  EXPECT_EQ(f->body.rfind("ply\n", 0), 0u);
  auto none = client_->Get("/map/files/7");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 404);
  EXPECT_EQ(json::parse(none->body)["error"]["code"], "not_found");

  // A mesh (pathToCadModel on the map) is preferred to the cloud.
  ASSERT_TRUE(kb_->Tell(std::vector<reason::Triple>{{store::Term::Iri(Kr("DemoKitchenMap")),
                                                     store::Term::Iri(Kr("pathToCadModel")),
                                                     store::Term::Literal(dir.Sub("surface.glb"))}})
                  .ok());
  r = client_->Get("/api/map");
  ASSERT_TRUE(r);
  map = json::parse(r->body);
  ASSERT_EQ(map["files"].size(), 1u) << map.dump();
  EXPECT_EQ(map["files"][0]["kind"], "mesh");
  EXPECT_EQ(map["files"][0]["name"], "surface.glb");
  // Named by the KB but not there: a 404 that says what to do.
  f = client_->Get("/map/files/0");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->status, 404);
  EXPECT_NE(f->body.find("re-run the import"), std::string::npos) << f->body;
}

TEST_F(HttpServerTest, ThePageGetsALighterGlbAndTheFileStaysAsItIs) {
  TempDir dir;
  const std::string glb = glb_test::QuadGlb(glb_test::Png(64, 48));
  std::ofstream(dir.Sub("mesh.glb"), std::ios::binary) << glb;
  ASSERT_TRUE(kb_->Tell(std::vector<reason::Triple>{{store::Term::Iri(Kr("DemoKitchenMap")),
                                                     store::Term::Iri(Kr("pathToCadModel")),
                                                     store::Term::Literal(dir.Sub("mesh.glb"))}})
                  .ok());
  HttpOptions o;
  o.page_max_texels = 1000;
  StartServer(o);
  auto r = client_->Get("/api/map");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json file = json::parse(r->body)["files"][0];
  EXPECT_EQ(file["url"], "/map/files/0");
  EXPECT_EQ(file["page_url"], "/map/files/0/page.glb");

  // The KB's file, byte for byte, with its length.
  auto f = client_->Get("/map/files/0");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->status, 200);
  EXPECT_EQ(f->body, glb);
  EXPECT_EQ(f->get_header_value("Content-Length"), std::to_string(glb.size()));
  EXPECT_EQ(f->get_header_value("Content-Type"), "model/gltf-binary");

  // The page's: a JPEG atlas within the texel budget, no normals.
  auto p = client_->Get("/map/files/0/page.glb");
  ASSERT_TRUE(p);
  ASSERT_EQ(p->status, 200) << p->body;
  EXPECT_EQ(p->get_header_value("Content-Length"), std::to_string(p->body.size()));
  EXPECT_EQ(p->get_header_value("X-Somkb-Page-Glb").rfind("lighter: 1 PNG as JPEG, 1 normals", 0),
            0u)
      << p->get_header_value("X-Somkb-Page-Glb");
  const auto page = glb_test::ReadGlb(p->body);
  ASSERT_TRUE(page.json.is_object());
  EXPECT_EQ(page.json["images"][0]["mimeType"], "image/jpeg");
  EXPECT_EQ(glb_test::JpegSize(page.View(page.json["images"][0]["bufferView"])),
            std::make_pair(36, 27));
  EXPECT_FALSE(page.json["meshes"][0]["primitives"][0]["attributes"].contains("NORMAL"));
  // (Smaller only for real atlases: a tiny gradient's PNG beats a JPEG's headers;
  // tests/server/web/page_test.mjs checks a 2600x2000 one.)

  // Rewritten (a new import): both are read again.
  const std::string glb2 = glb_test::QuadGlb(glb_test::Png(20, 10));
  std::ofstream(dir.Sub("mesh.glb"), std::ios::binary | std::ios::trunc) << glb2;
  f = client_->Get("/map/files/0");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->body, glb2);
  p = client_->Get("/map/files/0/page.glb");
  ASSERT_TRUE(p);
  const auto page2 = glb_test::ReadGlb(p->body);
  ASSERT_TRUE(page2.json.is_object());
  EXPECT_EQ(glb_test::JpegSize(page2.View(page2.json["images"][0]["bufferView"])),
            std::make_pair(20, 10));

  // One the rewrite does not know: sent as it is, and the header says why.
  const std::string draco = glb_test::QuadGlb(glb_test::Png(4, 4), "image/png",
                                              {{"extensionsUsed", {"KHR_draco_mesh_compression"}}});
  std::ofstream(dir.Sub("mesh.glb"), std::ios::binary | std::ios::trunc) << draco;
  p = client_->Get("/map/files/0/page.glb");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 200);
  EXPECT_EQ(p->body, draco);
  EXPECT_NE(p->get_header_value("X-Somkb-Page-Glb").find("as it is"), std::string::npos);

  // Only a .glb has a page copy; a file gone is a 404 that says what to do.
  auto none = client_->Get("/map/files/1/page.glb");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 404);
  std::filesystem::remove(dir.Sub("mesh.glb"));
  p = client_->Get("/map/files/0/page.glb");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 404);
  EXPECT_NE(p->body.find("re-run the import"), std::string::npos) << p->body;
}

TEST_F(HttpServerTest, MapSummaryHasTheCapturesCameraViews) {
  // Two views as `somkb import` records them: the camera's perceptions, its
  // optical frame (z forward) in the map. The first looks along +y from
  // (1, -2, 1.5), the second along -x from (3, 0, 1.2).
  auto told = kb_->AskAll(
      "rdf_assert(knowrob:'Camera_test', rdf:type, knowrob:'Camera'), "
      "perceive(knowrob:'Camera_test', [1,0,0,1, 0,0,1,-2, 0,-1,0,1.5, 0,0,0,1], 1800000000), "
      "perceive(knowrob:'Camera_test', [0,0,-1,3, 1,0,0,0, 0,-1,0,1.2, 0,0,0,1], 1800000001)");
  ASSERT_TRUE(told.ok()) << told.status();
  StartServer();
  auto r = client_->Get("/api/map");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  json views = json::parse(r->body)["views"];
  ASSERT_EQ(views.size(), 2u) << views.dump();
  std::vector<json> got(views.begin(), views.end());
  std::sort(got.begin(), got.end(), [](const json& a, const json& b) {
    return a["position"][0].get<double>() < b["position"][0].get<double>();
  });
  EXPECT_EQ(got[0], json({{"position", {1.0, -2.0, 1.5}}, {"forward", {0.0, 1.0, 0.0}}}));
  EXPECT_EQ(got[1], json({{"position", {3.0, 0.0, 1.2}}, {"forward", {-1.0, 0.0, 0.0}}}));
}

TEST_F(HttpServerTest, AskAnswersWithTheSocketProtocolsLines) {
  StartServer();
  auto r = PostAsk({{"query",
                     "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, "
                     "knowrob:openingTrajectory, Traj)"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/x-ndjson");
  EXPECT_EQ(r->get_header_value("Transfer-Encoding"), "chunked");
  auto lines = Lines(r->body);
  ASSERT_EQ(lines.size(), 2u) << r->body;
  EXPECT_EQ(lines[0]["id"], 1);
  EXPECT_EQ(lines[0]["solution"]["B"], Kr("Cupboard1"));
  EXPECT_EQ(lines[0]["solution"]["Traj"], Kr("OpeningTrajectory_Cupboard1"));
  // Keys in the goal's order, as on the socket.
  EXPECT_LT(r->body.find("\"B\""), r->body.find("\"Traj\""));
  EXPECT_EQ(lines[1], json({{"id", 1}, {"done", true}, {"count", 1}}));

  // The whole socket request is accepted as it is, id echoed; format text.
  r = PostAsk({{"id", "q7"}, {"op", "ask"}, {"query", "member(X, [a, 'B'])"}, {"format", "text"}});
  ASSERT_TRUE(r);
  lines = Lines(r->body);
  ASSERT_EQ(lines.size(), 3u) << r->body;
  EXPECT_EQ(lines[0]["id"], "q7");
  EXPECT_EQ(lines[1]["solution"]["X"], "'B'");
  EXPECT_EQ(lines[2]["count"], 2);

  r = PostAsk({{"query", "member(X, [1, 2, 3, 4])"}, {"limit", 2}});
  ASSERT_TRUE(r);
  lines = Lines(r->body);
  ASSERT_EQ(lines.size(), 3u) << r->body;
  EXPECT_EQ(lines[2]["count"], 2);

  // time: the reference time of holds/object_pose_at_time, as on the socket.
  r = PostAsk(
      {{"query", "object_pose_at_time(knowrob:'Cup67', 1700000300, P)"}, {"time", 1700000300}});
  ASSERT_TRUE(r);
  lines = Lines(r->body);
  ASSERT_EQ(lines.size(), 2u) << r->body;
  EXPECT_NEAR(lines[0]["solution"]["P"][11].get<double>(), 0.95, 1e-6);
}

TEST_F(HttpServerTest, AskStreamsSolutionsBeforeTheSearchEnds) {
  StartServer();
  // One solution, then a search that runs until its time limit.
  std::string body;
  Clock::time_point first{};
  httplib::Request req;
  req.method = "POST";
  req.path = "/api/ask";
  req.body = json({{"query", "(X = found ; repeat, fail)"}, {"timeout_ms", 1500}}).dump();
  req.set_header("Content-Type", "application/json");
  req.content_receiver = [&](const char* data, size_t n, uint64_t, uint64_t) {
    if (first == Clock::time_point{} && std::string(data, n).find("solution") != std::string::npos)
      first = Clock::now();
    body.append(data, n);
    return true;
  };
  const auto t0 = Clock::now();
  auto streamed = client_->send(req);
  const auto end = Clock::now();
  ASSERT_TRUE(streamed);
  ASSERT_NE(first, Clock::time_point{}) << body;
  // The solution arrived long before the search gave up (1.5 s later).
  EXPECT_LT(first - t0, std::chrono::milliseconds(1000));
  EXPECT_GE(end - t0, std::chrono::milliseconds(1400));
  EXPECT_NE(body.find("\"timeout\""), std::string::npos) << body;
}

TEST_F(HttpServerTest, LimitsAndErrorsAreTheSocketsCodes) {
  HttpOptions o;
  o.max_timeout_ms = 300;
  o.max_body_bytes = 2000;
  StartServer(o);
  // timeout_ms is capped by the server's ceiling.
  const auto t0 = Clock::now();
  auto r = PostAsk({{"query", "repeat, fail"}, {"timeout_ms", 100000}});
  ASSERT_TRUE(r);
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(5));
  auto lines = Lines(r->body);
  ASSERT_EQ(lines.size(), 1u) << r->body;
  EXPECT_EQ(lines[0]["error"]["code"], "timeout");

  r = PostAsk({{"query", "member(X, [1"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "syntax_error");

  r = client_->Post("/api/ask", "{not json", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "bad_json");

  r = PostAsk({{"query", "true"}, {"limit", -1}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "bad_field");

  r = PostAsk({{"op", "stats"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "unknown_op");

  r = PostAsk({{"query", "atom_length(X, 3)"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "exception");

  r = PostAsk({{"query", "X = '" + std::string(3000, 'a') + "'"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "too_large");

  auto missing = client_->Get("/no/such/page");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(Lines(missing->body).at(0)["error"]["code"], "not_found");
}

TEST_F(HttpServerTest, ReadOnlyUnlessTellsAreAllowed) {
  StartServer();
  const std::string goal = "rdf_assert(knowrob:'Mug9', rdf:type, knowrob:'Cup')";
  auto r = PostAsk({{"query", goal}});
  ASSERT_TRUE(r);
  auto lines = Lines(r->body);
  ASSERT_EQ(lines.size(), 1u) << r->body;
  EXPECT_EQ(lines[0]["error"]["code"], "exception");
  EXPECT_NE(lines[0]["error"]["message"].get<std::string>().find("permission_error"),
            std::string::npos)
      << r->body;
  for (const char* g : {"rdf_retractall(knowrob:'Cup67', _, _)",
                        "perceive(knowrob:'Cup67', [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], 5)"}) {
    r = PostAsk({{"query", g}});
    ASSERT_TRUE(r);
    EXPECT_NE(r->body.find("permission_error"), std::string::npos) << g << ": " << r->body;
  }
  auto check = kb_->AskAll("rdf_has(knowrob:'Mug9', _, _)");
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->empty());
  check = kb_->AskAll("rdf_has(knowrob:'Cup67', rdf:type, _)");
  ASSERT_TRUE(check.ok());
  EXPECT_FALSE(check->empty());

  const json tell = {{"triples", {{"knowrob:Mug9", "rdf:type", "knowrob:Cup"}}}};
  r = client_->Post("/api/tell", tell.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "permission_denied");

  server_.reset();
  HttpOptions o;
  o.allow_tell = true;
  StartServer(o);
  r = client_->Post("/api/tell", tell.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Lines(r->body).at(0)["count"], 1);
  r = PostAsk({{"query", "rdf_assert(knowrob:'Mug10', rdf:type, knowrob:'Cup')"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(Lines(r->body).back()["done"], true) << r->body;
  check = kb_->AskAll("rdf_has(knowrob:'Mug10', rdf:type, knowrob:'Cup')");
  ASSERT_TRUE(check.ok());
  EXPECT_EQ(check->size(), 1u);
}

TEST_F(HttpServerTest, LoopbackByDefaultAndRemoteNeedsTheFlag) {
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("127.4.5.6"));
  EXPECT_TRUE(IsLoopbackHost("::1"));
  EXPECT_TRUE(IsLoopbackHost("localhost"));
  EXPECT_FALSE(IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackHost("192.168.1.5"));
  EXPECT_FALSE(IsLoopbackHost("128.0.0.1"));
  EXPECT_EQ(HttpOptions().host, "127.0.0.1");

  HttpOptions o;
  o.host = "0.0.0.0";
  auto s = HttpServer::Start(backend_.get(), o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("--http-allow-remote"), std::string::npos)
      << s.status().message();

  // On the loopback without a token, a Host that is not the loopback (a DNS
  // rebinding page) is refused.
  StartServer();
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
  auto r = client_->Get("/api/stats", httplib::Headers{{"Host", "evil.example:80"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = client_->Get("/api/stats");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;

  // Cross-site POSTs: without JSON's content type, or from another origin.
  r = client_->Post("/api/ask", R"({"query":"true"})", "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
  r = client_->Post("/api/ask", httplib::Headers{{"Origin", "http://evil.example"}},
                    R"({"query":"true"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  // Another port of the loopback is another site (some other local server's page).
  r = client_->Post("/api/ask", httplib::Headers{{"Origin", "http://127.0.0.1:1"}},
                    R"({"query":"true"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = client_->Post(
      "/api/ask",
      httplib::Headers{{"Origin", "http://127.0.0.1:" + std::to_string(server_->port())}},
      R"({"query":"true"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
}

TEST_F(HttpServerTest, TokenIsRequiredWhenSet) {
  HttpOptions o;
  o.token = "0123456789abcdef0123";
  StartServer(o);
  EXPECT_EQ(server_->url(),
            "http://127.0.0.1:" + std::to_string(server_->port()) + "/?token=0123456789abcdef0123");
  auto r = client_->Get("/api/stats");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(Lines(r->body).at(0)["error"]["code"], "permission_denied");
  r = client_->Get("/api/stats", httplib::Headers{{"Authorization", "Bearer wrong"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  r = client_->Get("/api/stats",
                   httplib::Headers{{"Authorization", "Bearer 0123456789abcdef0123"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  // Opening the page with ?token= sets the cookie the page's requests then carry.
  r = client_->Get("/?token=0123456789abcdef0123");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->get_header_value("Set-Cookie").find("somkb_token=0123456789abcdef0123"),
            std::string::npos);
  r = client_->Get("/api/objects",
                   httplib::Headers{{"Cookie", "a=b; somkb_token=0123456789abcdef0123"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = client_->Post("/api/ask", httplib::Headers{{"Cookie", "somkb_token=nope"}},
                    R"({"query":"true"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
}

TEST_F(HttpServerTest, ServesThePageAndThreeFromTheBinary) {
  if (WebAssets().empty()) GTEST_SKIP() << "built with -DSOMKB_WITH_WEB_PAGE=OFF: no page to serve";
  StartServer();
  auto r = client_->Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(r->body.find("src=\"/assets/app.js\""), std::string::npos);
  // One script, bundled at build time: no import map, no module graph to fetch.
  EXPECT_EQ(r->body.find("importmap"), std::string::npos);
  // Served as it is even to a browser that accepts brotli (httplib would
  // otherwise compress it at its slowest setting on every load).
  auto app =
      client_->Get("/assets/app.js", httplib::Headers{{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(app);
  EXPECT_EQ(app->status, 200);
  EXPECT_EQ(app->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
  EXPECT_EQ(app->get_header_value("Content-Encoding"), "");
  // The page's own code (its glTF texture plugin), three.js (its revision
  // constant and licence) and an addon (GLTFLoader's extension names) in it.
  EXPECT_NE(app->body.find("somkb_fitted_textures"), std::string::npos);
  EXPECT_NE(app->body.find("\"160\""), std::string::npos);
  EXPECT_NE(app->body.find("Three.js Authors"), std::string::npos);
  EXPECT_NE(app->body.find("KHR_materials_volume"), std::string::npos);
  // Minified and tree-shaken: smaller than three.js's own minified module was.
  EXPECT_LT(app->body.size(), 670000u);
  EXPECT_EQ(client_->Get("/assets/three.module.min.js")->status, 404);
  auto objects = client_->Get("/api/objects", httplib::Headers{{"Accept-Encoding", "br"}});
  ASSERT_TRUE(objects);
  EXPECT_EQ(objects->get_header_value("Content-Encoding"), "");
}

}  // namespace
}  // namespace somkb::server
