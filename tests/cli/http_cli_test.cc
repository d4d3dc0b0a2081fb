// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb serve --http` through the real binary (SOMKB_EXE): a bad address and
// a non-loopback address without --http-allow-remote fail before serving
// (exit 2, a message saying what to do); a remote server refuses requests
// without its printed token; tells over HTTP need --http-allow-tell, and what
// they tell is in the KB file afterwards.
#include <gtest/gtest.h>
#include <httplib.h>  // NOLINT(build/include_order)
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/run_somkb.h"

namespace {

namespace fs = std::filesystem;
using somkb::cli_testing::Outcome;
using somkb::cli_testing::RunSomkb;

class HttpCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("somkb_http_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "kb.db").string();
    std::ofstream ttl(dir_ / "small.ttl");
    ttl << "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .\n"
           "knowrob:Cup1 a knowrob:Cup .\n";
    ttl.close();
    Outcome load = Somkb({"--kb", db_, "-q", "load", (dir_ / "small.ttl").string()});
    ASSERT_EQ(load.code, 0) << load.err;
  }
  void TearDown() override {
    StopServer();
    fs::remove_all(dir_);
  }

  Outcome Somkb(const std::vector<std::string>& args) const {
    return RunSomkb(SOMKB_EXE, args, dir_);
  }

  // Starts `somkb --kb kb.db -q serve EXTRA...` and reads the URL it prints
  // ("map page: URL") from its stdout; "" when it printed none in 30 s.
  std::string StartServer(const std::vector<std::string>& extra) {
    std::vector<std::string> args = {SOMKB_EXE, "--kb", db_, "-q", "serve"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) return "";
    server_ = fork();
    if (server_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      execv(SOMKB_EXE, argv.data());
      _exit(127);
    }
    close(fds[1]);
    std::string out;
    auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    char buf[256];
    while (out.find('\n') == std::string::npos && std::chrono::steady_clock::now() < end) {
      ssize_t n = read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<size_t>(n));
    }
    close(fds[0]);
    // std::regex is avoided here: GCC 12 warns inside it under ASan (-Werror).
    const std::string key = "map page: ";
    const auto at = out.find(key);
    if (at == std::string::npos) return "";
    const auto start = at + key.size();
    const std::string url = out.substr(start, out.find_first_of(" \t\r\n", start) - start);
    return url.rfind("http://", 0) == 0 ? url : "";
  }

  // SIGTERM, as Ctrl-C would; the exit status (-1 when it did not exit).
  int StopServer() {
    if (server_ <= 0) return -1;
    kill(server_, SIGTERM);
    int status = 0;
    waitpid(server_, &status, 0);
    server_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // The port of a printed URL (http://HOST:PORT/...).
  static int PortOf(const std::string& url) {
    const auto host = url.find("://");
    const auto colon = url.find(':', host == std::string::npos ? 0 : host + 3);
    if (colon == std::string::npos) return -1;
    std::size_t digits = 0;
    while (colon + 1 + digits < url.size() &&
           std::isdigit(static_cast<unsigned char>(url[colon + 1 + digits])))
      ++digits;
    if (digits == 0 || colon + 1 + digits >= url.size() || url[colon + 1 + digits] != '/')
      return -1;
    return std::stoi(url.substr(colon + 1, digits));
  }

  fs::path dir_;
  std::string db_;
  pid_t server_ = -1;
};

TEST_F(HttpCliTest, BadAddressesFailBeforeServing) {
  Outcome r = Somkb({"--kb", db_, "serve", "--http", "localhost:port"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--http 'localhost:port' is not HOST:PORT (e.g. 127.0.0.1:8080"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "");

  Outcome big = Somkb({"--kb", db_, "serve", "--http", "127.0.0.1:70000"});
  EXPECT_EQ(big.code, 2);
  EXPECT_NE(big.err.find("is not HOST:PORT"), std::string::npos) << big.err;

  // Another machine's address: allowed by flag, but there is nothing to bind.
  Outcome absent = Somkb({"--kb", db_, "serve", "--http", "192.0.2.1:8080", "--http-allow-remote"});
  EXPECT_EQ(absent.code, 2);
  EXPECT_NE(absent.err.find("cannot listen for HTTP on 192.0.2.1:8080"), std::string::npos)
      << absent.err;
  EXPECT_EQ(absent.out, "");
}

TEST_F(HttpCliTest, RemoteNeedsTheFlagAndThenTheToken) {
  Outcome refused = Somkb({"--kb", db_, "serve", "--http", "0.0.0.0:0"});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("serving HTTP on 0.0.0.0 (not the loopback) lets other machines "
                             "read the KB: pass --http-allow-remote"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(refused.out, "");

  const std::string url = StartServer({"--http", "0.0.0.0:0", "--http-allow-remote"});
  ASSERT_NE(url, "");
  const auto q = url.rfind("?token=");
  ASSERT_NE(q, std::string::npos) << url;
  const std::string token = url.substr(q + 7);
  ASSERT_EQ(token.size(), 32u) << url;
  ASSERT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << url;
  httplib::Client c("127.0.0.1", PortOf(url));
  c.set_read_timeout(30, 0);
  auto none = c.Get("/api/stats");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_NE(none->body.find("this server needs its token"), std::string::npos) << none->body;
  auto wrong = c.Get("/api/stats", {{"Authorization", "Bearer " + std::string(32, '0')}});
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  auto page = c.Get("/?token=" + token);
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  auto ok = c.Get("/api/stats", {{"Authorization", "Bearer " + token}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(StopServer(), 0);

  // A token from a file: too short is refused with what the file needs.
  { std::ofstream(dir_ / "short.token") << "abc\n"; }
  Outcome shorter = Somkb({"--kb", db_, "serve", "--http", "0.0.0.0:0", "--http-allow-remote",
                           "--http-token-file", (dir_ / "short.token").string()});
  EXPECT_EQ(shorter.code, 2);
  EXPECT_NE(shorter.err.find("cannot read a token of 16 or more characters"), std::string::npos)
      << shorter.err;
  { std::ofstream(dir_ / "good.token") << "0123456789abcdefXYZ\n"; }
  const std::string url2 = StartServer({"--http", "0.0.0.0:0", "--http-allow-remote",
                                        "--http-token-file", (dir_ / "good.token").string()});
  ASSERT_NE(url2, "");
  EXPECT_NE(url2.find("?token=0123456789abcdefXYZ"), std::string::npos) << url2;
  httplib::Client c2("127.0.0.1", PortOf(url2));
  c2.set_read_timeout(30, 0);
  auto filed = c2.Get("/api/stats", {{"Authorization", "Bearer 0123456789abcdefXYZ"}});
  ASSERT_TRUE(filed);
  EXPECT_EQ(filed->status, 200) << filed->body;
  auto unfiled = c2.Get("/api/stats");
  ASSERT_TRUE(unfiled);
  EXPECT_EQ(unfiled->status, 401);
}

TEST_F(HttpCliTest, LoopbackNeedsNoTokenAndTellsNeedTheFlag) {
  const std::string tell = R"({"op":"tell","triples":[["knowrob:Cup2","rdf:type","knowrob:Cup"]]})";
  const std::string url = StartServer({"--http", "127.0.0.1:0"});
  ASSERT_NE(url, "");
  EXPECT_EQ(url.find("token"), std::string::npos) << url;
  {
    httplib::Client c("127.0.0.1", PortOf(url));
    c.set_read_timeout(30, 0);
    auto stats = c.Get("/api/stats");
    ASSERT_TRUE(stats);
    EXPECT_EQ(stats->status, 200);
    auto denied = c.Post("/api/tell", tell, "application/json");
    ASSERT_TRUE(denied);
    EXPECT_EQ(denied->status, 403);
    EXPECT_NE(denied->body.find("start it with --http-allow-tell"), std::string::npos)
        << denied->body;
    // Nor may an ask change the KB.
    auto write = c.Post("/api/ask", R"j({"query":"rdf_assert(knowrob:'Cup3', rdf:type, a)"})j",
                        "application/json");
    ASSERT_TRUE(write);
    EXPECT_NE(write->body.find("permission"), std::string::npos) << write->body;
  }
  EXPECT_EQ(StopServer(), 0);

  const std::string url2 = StartServer({"--http", "127.0.0.1:0", "--http-allow-tell"});
  ASSERT_NE(url2, "");
  {
    httplib::Client c("127.0.0.1", PortOf(url2));
    c.set_read_timeout(30, 0);
    auto told = c.Post("/api/tell", tell, "application/json");
    ASSERT_TRUE(told);
    EXPECT_EQ(told->status, 200) << told->body;
    EXPECT_NE(told->body.find("\"done\":true"), std::string::npos) << told->body;
  }
  EXPECT_EQ(StopServer(), 0);
  Outcome q = Somkb({"--kb", db_, "-q", "query", "rdf_has(knowrob:'Cup2', rdf:type, T)"});
  EXPECT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(q.out, "T = 'http://knowrob.org/kb/knowrob.owl#Cup'.\n");
}

}  // namespace
