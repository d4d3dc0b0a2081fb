// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/http_server.h"

#include <arpa/inet.h>
#include <httplib.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "somkb/server/map_view.h"
#include "somkb/server/page_glb.h"
#include "somkb/server/web_assets.h"

namespace somkb::server {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kNdjson = "application/x-ndjson";
// With the charset: not compressed by httplib (see the assets in Routes()).
constexpr const char* kJson = "application/json; charset=utf-8";

std::string ErrorLine(const RequestId& id, ErrorCode code, std::string_view message) {
  std::string out;
  AppendError(id, code, message, &out);
  return out;
}

// The HTTP status of an error reply that comes before any solution.
int HttpStatus(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadJson:
    case ErrorCode::kUnknownOp:
    case ErrorCode::kBadField:
    case ErrorCode::kSyntaxError:
      return 400;
    case ErrorCode::kPermissionDenied:
      return 403;
    case ErrorCode::kNotFound:
      return 404;
    case ErrorCode::kTooLarge:
      return 413;
    case ErrorCode::kBusy:
    case ErrorCode::kShuttingDown:
      return 503;
    default:
      return 500;
  }
}

std::string RandomToken() {
  std::random_device rd;  // /dev/urandom on Linux
  static const char* kHex = "0123456789abcdef";
  std::string t;
  for (int i = 0; i < 32; ++i) t.push_back(kHex[rd() & 15u]);
  return t;
}

// Constant time in the token's length: a wrong guess tells nothing by timing.
bool SameToken(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// The host part of a Host header ("127.0.0.1:8080", "[::1]:80", "localhost").
std::string HostName(const std::string& host_header) {
  if (!host_header.empty() && host_header[0] == '[') {
    auto end = host_header.find(']');
    return end == std::string::npos ? host_header : host_header.substr(1, end - 1);
  }
  auto colon = host_header.rfind(':');
  return colon == std::string::npos ? host_header : host_header.substr(0, colon);
}

std::string CookieValue(const std::string& cookies, const std::string& name) {
  std::istringstream in(cookies);
  std::string part;
  while (std::getline(in, part, ';')) {
    size_t b = part.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    part = part.substr(b);
    if (part.compare(0, name.size() + 1, name + "=") == 0) return part.substr(name.size() + 1);
  }
  return {};
}

std::string ContentTypeOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".gltf") return "model/gltf+json";
  return "application/octet-stream";
}

bool IsGlb(const std::string& path) { return std::filesystem::path(path).extension() == ".glb"; }

// A map file's bytes as read once (or the page's lighter .glb made from
// them), shared by every reply that sends them; `note` says how the page's
// .glb was made (or why the file is sent as it is).
struct Bytes {
  Status status = Status::Ok();
  std::shared_ptr<const std::string> data;
  std::string note;
};

// A reply of `bytes` with its length and without a copy.
void SendBytes(httplib::Response& res,
               std::shared_ptr<const std::string> bytes,
               const std::string& type) {
  if (bytes->empty()) return res.set_content("", type);
  const size_t size = bytes->size();
  res.set_content_provider(
      size, type,
      [bytes = std::move(bytes)](size_t offset, size_t length, httplib::DataSink& sink) {
        return sink.write(bytes->data() + offset, length);
      });
}

// One streamed ask: the cursor and the state its chunks carry on.
struct AskStream {
  std::atomic<bool> cancel{false};
  std::unique_ptr<AskCursor> cursor;
  RequestId id;
  uint64_t limit = 0;
  uint64_t count = 0;
  Clock::time_point deadline;
  bool finished = false;
};

}  // namespace

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return (ntohl(a.s_addr) >> 24) == 127;
  return false;
}

std::string HttpOptions::Validate() const {
  if (host.empty()) return "the HTTP address needs a host, e.g. 127.0.0.1:8080";
  if (port < 0 || port > 65535) return "the HTTP port must be 0..65535";
  if (!IsLoopbackHost(host) && !allow_remote)
    return "serving HTTP on " + host +
           " (not the loopback) lets other machines read the KB: pass --http-allow-remote "
           "(a token is then required) or use 127.0.0.1";
  if (threads < 2) return "the HTTP server needs at least 2 threads";
  if (default_timeout_ms == 0 || max_timeout_ms == 0) return "timeouts must be > 0 ms";
  if (page_max_texels == 0) return "page_max_texels must be > 0";
  return {};
}

class HttpServer::Impl {
 public:
  Impl(Backend* backend, HttpOptions o) : backend_(backend), opt_(std::move(o)) {
    if (opt_.token.empty() && !IsLoopbackHost(opt_.host)) opt_.token = RandomToken();
    limits_.timeout = std::chrono::milliseconds(opt_.default_timeout_ms);
    limits_.max_inferences = opt_.max_inferences;
    limits_.max_memory_bytes = opt_.max_memory_bytes;
    page_glb_.max_texels = opt_.page_max_texels;
  }

  Status Bind() {
    const size_t threads = opt_.threads;
    http_.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    http_.set_payload_max_length(opt_.max_body_bytes);
    http_.set_keep_alive_timeout(2);
    // httplib closes a keep-alive connection after 5 requests by default: a
    // console asking in a loop would pay a new connection every fifth ask.
    http_.set_keep_alive_max_count(1000);
    http_.set_tcp_nodelay(true);
    http_.set_pre_routing_handler(
        [this](const httplib::Request& req, httplib::Response& res) { return Guard(req, res); });
    http_.set_error_handler(
        httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          ErrorCode code = res.status == 413   ? ErrorCode::kTooLarge
                           : res.status == 404 ? ErrorCode::kNotFound
                                               : ErrorCode::kBadField;
          std::string what =
              res.status == 413 ? "the request body exceeds the server's limit"
              : res.status == 404
                  ? "no such page: the API is under /api (see somkb/server/http_server.h)"
                  : "the request was refused";
          res.set_content(ErrorLine(nullptr, code, what), kNdjson);
          return httplib::Server::HandlerResponse::Handled;
        }));
    Routes();
    if (opt_.port == 0) {
      port_ = http_.bind_to_any_port(opt_.host);
      if (port_ < 0)
        return IOError("cannot listen for HTTP on " + opt_.host +
                       ": check the address is one of this machine's");
    } else {
      if (!http_.bind_to_port(opt_.host, opt_.port))
        return IOError("cannot listen for HTTP on " + opt_.host + ":" + std::to_string(opt_.port) +
                       ": the port is taken or the address is not this machine's; "
                       "pick another port (or 0 for any free one)");
      port_ = opt_.port;
    }
    prep_ = std::thread([this] { Prepare(); });
    thread_ = std::thread([this] { http_.listen_after_bind(); });
    return Status::Ok();
  }

  void Stop() {
    std::lock_guard<std::mutex> lock(stop_mu_);
    if (prep_.joinable()) {
      {
        std::lock_guard<std::mutex> l(prep_mu_);
        prep_stop_ = true;
      }
      prep_cv_.notify_all();
      prep_.join();
    }
    if (!thread_.joinable()) return;
    http_.stop();
    thread_.join();
  }

  int port() const { return port_; }
  const std::string& token() const { return opt_.token; }
  std::string url() const {
    std::string host = opt_.host.find(':') != std::string::npos ? "[" + opt_.host + "]" : opt_.host;
    std::string u = "http://" + host + ":" + std::to_string(port_) + "/";
    if (!opt_.token.empty()) u += "?token=" + opt_.token;
    return u;
  }

 private:
  using HR = httplib::Server::HandlerResponse;

  static HR Refuse(httplib::Response& res, int status, ErrorCode code, const std::string& why) {
    res.status = status;
    res.set_content(ErrorLine(nullptr, code, why), kNdjson);
    return HR::Handled;
  }

  // Runs before every route: who may ask what.
  HR Guard(const httplib::Request& req, httplib::Response& res) {
    if (opt_.token.empty()) {
      // Only loopback names: a page elsewhere that rebinds its DNS name to
      // 127.0.0.1 still sends its own name as Host.
      if (!IsLoopbackHost(HostName(req.get_header_value("Host"))))
        return Refuse(res, 403, ErrorCode::kPermissionDenied,
                      "Host '" + req.get_header_value("Host") +
                          "' is not the loopback: open the page as http://127.0.0.1:PORT/");
    } else {
      std::string given;
      const std::string auth = req.get_header_value("Authorization");
      if (auth.rfind("Bearer ", 0) == 0) given = auth.substr(7);
      if (given.empty()) given = CookieValue(req.get_header_value("Cookie"), "somkb_token");
      if (given.empty() && req.has_param("token")) given = req.get_param_value("token");
      if (!SameToken(given, opt_.token))
        return Refuse(res, 401, ErrorCode::kPermissionDenied,
                      "this server needs its token: open the URL it printed at start "
                      "(…/?token=T) or send 'Authorization: Bearer T'");
      if (req.has_param("token") && req.method == "GET" && req.path == "/")
        res.set_header("Set-Cookie", "somkb_token=" + opt_.token + "; HttpOnly; SameSite=Strict");
    }
    if (req.method == "POST") {
      // A form or fetch from another site can send text/plain without asking;
      // application/json makes the browser ask first, and nothing here says yes.
      const std::string type = req.get_header_value("Content-Type");
      if (type.rfind("application/json", 0) != 0)
        return Refuse(res, 415, ErrorCode::kBadJson,
                      "POST bodies must be JSON sent with Content-Type: application/json");
      // Host and port: another local server's page is another origin too.
      const std::string origin = req.get_header_value("Origin");
      const size_t scheme = origin.find("://");
      if (!origin.empty() && (scheme == std::string::npos ||
                              origin.substr(scheme + 3) != req.get_header_value("Host")))
        return Refuse(res, 403, ErrorCode::kPermissionDenied,
                      "cross-origin request from " + origin + " refused");
    }
    return HR::Unhandled;
  }

  void Routes() {
    for (const WebAsset& a : WebAssets()) {
      const WebAsset* asset = &a;
      // httplib compresses text/*, application/javascript and application/json
      // replies with brotli at its highest quality when the browser accepts it:
      // seconds for three.js on this machine, per load. A charset parameter
      // keeps the type valid and the reply as it is (loopback needs no compression).
      const std::string type = std::string(a.content_type) + "; charset=utf-8";
      http_.Get(std::string(a.path),
                [asset, type](const httplib::Request&, httplib::Response& res) {
                  res.set_content(asset->data.data(), asset->data.size(), type);
                  res.set_header("Cache-Control", "no-cache");
                });
    }
    if (WebAssets().empty()) {
      http_.Get("/", [](const httplib::Request&, httplib::Response& res) {
        res.set_content(
            "somkb was built without its map page (-DSOMKB_WITH_WEB_PAGE=OFF): run "
            "tools/bootstrap and rebuild; the API under /api works.\n",
            "text/plain");
      });
    }
    // Browsers ask for it unprompted; no icon rather than a 404 in the console.
    http_.Get("/favicon.ico",
              [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
    http_.Get("/api/map", [this](const httplib::Request&, httplib::Response& res) {
      std::vector<MapFile> files;
      auto summary = MapSummary(*backend_, limits_, &files);
      if (!summary.ok()) return ReplyStatus(res, summary.status());
      // The page asks for this first (index.html, before its script has
      // loaded): the lighter .glb it fetches next is made meanwhile.
      std::vector<std::string> glbs;
      for (size_t i = 0; i < files.size(); ++i) {
        if (!IsGlb(files[i].path)) continue;
        (*summary)["files"][i]["page_url"] = "/map/files/" + std::to_string(i) + "/page.glb";
        glbs.push_back(files[i].path);
      }
      {
        std::lock_guard<std::mutex> lock(files_mu_);
        files_ = std::move(files);
      }
      if (!glbs.empty()) {
        {
          std::lock_guard<std::mutex> lock(prep_mu_);
          prep_queue_.insert(prep_queue_.end(), glbs.begin(), glbs.end());
        }
        prep_cv_.notify_all();
      }
      res.set_content(summary->dump(), kJson);
    });
    http_.Get("/api/objects", [this](const httplib::Request& req, httplib::Response& res) {
      std::optional<double> time;
      if (req.has_param("time")) {
        const std::string t = req.get_param_value("time");
        char* end = nullptr;
        double d = std::strtod(t.c_str(), &end);
        if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(d))
          return Reply(res, 400, ErrorCode::kBadField,
                       "time '" + t + "' is not a number of seconds since the epoch");
        time = d;
      }
      auto objects = MapObjects(*backend_, time, limits_);
      if (!objects.ok()) return ReplyStatus(res, objects.status());
      res.set_content(objects->dump(), kJson);
    });
    http_.Get(R"(/map/files/(\d+))", [this](const httplib::Request& req, httplib::Response& res) {
      MapFile f;
      if (!FileAt(req.matches[1], res, &f)) return;
      Bytes b = Original(f.path);
      if (!b.status.ok()) return FileError(res, f, b.status);
      SendBytes(res, b.data, ContentTypeOf(f.path));
    });
    // The file the page draws: for a .glb, its lighter copy (page_glb.h).
    http_.Get(R"(/map/files/(\d+)/page\.glb)",
              [this](const httplib::Request& req, httplib::Response& res) {
                MapFile f;
                if (!FileAt(req.matches[1], res, &f)) return;
                if (!IsGlb(f.path))
                  return Reply(res, 404, ErrorCode::kNotFound,
                               "map file " + std::string(req.matches[1]) +
                                   " is not a .glb: the page loads it from /map/files/N");
                Bytes b = ForPage(f.path);
                if (!b.status.ok()) return FileError(res, f, b.status);
                res.set_header("X-Somkb-Page-Glb", b.note);
                res.set_header("Cache-Control", "no-cache");
                SendBytes(res, b.data, "model/gltf-binary");
              });
    http_.Get("/api/stats", [this](const httplib::Request&, httplib::Response& res) {
      auto stats = backend_->Stats();
      if (!stats.ok()) return ReplyStatus(res, stats.status());
      res.set_content(stats->dump(), kJson);
    });
    http_.Post("/api/ask",
               [this](const httplib::Request& req, httplib::Response& res) { Ask(req, res); });
    http_.Post("/api/tell",
               [this](const httplib::Request& req, httplib::Response& res) { TellOp(req, res); });
  }

  // The Nth file of the map summary into *f, or a 404 reply and false.
  bool FileAt(const std::string& index, httplib::Response& res, MapFile* f) {
    const size_t n = std::stoul(index);
    std::lock_guard<std::mutex> lock(files_mu_);
    if (files_.empty()) {
      // The page asks /api/map first; a direct link still works.
      std::vector<MapFile> files;
      auto summary = MapSummary(*backend_, limits_, &files);
      if (!summary.ok()) {
        ReplyStatus(res, summary.status());
        return false;
      }
      files_ = std::move(files);
    }
    if (n >= files_.size()) {
      Reply(res, 404, ErrorCode::kNotFound,
            "no map file " + index + ": see /api/map for the files");
      return false;
    }
    *f = files_[n];
    return true;
  }

  static void FileError(httplib::Response& res, const MapFile& f, const Status& st) {
    Reply(
        res, 404, ErrorCode::kNotFound,
        st.message() + " (named by <" + f.map + ">): re-run the import or fix the path in the KB");
  }

  std::filesystem::path Resolve(const std::string& path) const {
    std::filesystem::path p(path);
    std::error_code ec;
    if (p.is_relative() && !opt_.base_dir.empty() && !std::filesystem::exists(p, ec))
      p = std::filesystem::path(opt_.base_dir) / p;
    return p;
  }

  // The file's size and modification time: a file rewritten since (a new
  // import) is read again.
  static std::string Stamp(const std::filesystem::path& p) {
    std::error_code ec1, ec2;
    auto size = std::filesystem::file_size(p, ec1);
    auto time = std::filesystem::last_write_time(p, ec2);
    if (ec1 || ec2) return "missing";
    return std::to_string(size) + "@" + std::to_string(time.time_since_epoch().count());
  }

  // The value cached under `key` for the file's current stamp, made by
  // `make` once (callers asking meanwhile wait for it).
  template <typename Make>
  Bytes Cached(const std::string& key, const std::string& stamp, Make make) {
    std::promise<Bytes> promise;
    std::shared_future<Bytes> value;
    bool mine = false;
    {
      std::lock_guard<std::mutex> lock(cache_mu_);
      auto& e = cache_[key];
      if (e.first != stamp || !e.second.valid()) {
        e.first = stamp;
        e.second = promise.get_future().share();
        mine = true;
      }
      value = e.second;
    }
    if (mine) promise.set_value(make());
    return value.get();
  }

  Bytes Original(const std::string& path) {
    const std::filesystem::path p = Resolve(path);
    return Cached("file " + p.string(), Stamp(p), [&p] {
      Bytes b;
      std::ifstream in(p, std::ios::binary);
      std::error_code ec;
      const auto size = std::filesystem::file_size(p, ec);
      if (!in || ec) {
        b.status = NotFoundError("the map file " + p.string() + " cannot be read");
        return b;
      }
      auto data = std::make_shared<std::string>(size, '\0');
      if (!in.read(data->data(), static_cast<std::streamsize>(size))) {
        b.status = IOError("the map file " + p.string() + " cannot be read to its end");
        return b;
      }
      b.data = std::move(data);
      return b;
    });
  }

  Bytes ForPage(const std::string& path) {
    const std::filesystem::path p = Resolve(path);
    return Cached("page " + p.string(), Stamp(p), [this, &path] {
      Bytes b = Original(path);
      if (!b.status.ok()) return b;
      PageGlbStats stats;
      auto light = PageGlb(*b.data, page_glb_, &stats);
      if (!light.ok()) {
        // Served as it is: the page draws it as any glb, only slower.
        b.note = "as it is: " + light.status().message();
        return b;
      }
      b.note = "lighter: " + std::to_string(stats.images_reencoded) + " PNG as JPEG, " +
               std::to_string(stats.normals_dropped) + " normals dropped, " +
               std::to_string(b.data->size()) + " -> " + std::to_string(light->size()) + " bytes";
      b.data = std::make_shared<const std::string>(std::move(light).value());
      return b;
    });
  }

  // Makes the page's .glbs that /api/map named, one after the other.
  void Prepare() {
    for (;;) {
      std::string path;
      {
        std::unique_lock<std::mutex> lock(prep_mu_);
        prep_cv_.wait(lock, [this] { return prep_stop_ || !prep_queue_.empty(); });
        if (prep_stop_) return;
        path = std::move(prep_queue_.back());
        prep_queue_.pop_back();
      }
      ForPage(path);
    }
  }

  static void Reply(httplib::Response& res, int status, ErrorCode code, const std::string& why) {
    res.status = status;
    res.set_content(ErrorLine(nullptr, code, why), kNdjson);
  }
  static void ReplyStatus(httplib::Response& res, const Status& st) {
    ErrorCode code = ErrorCodeFromStatus(st, true);
    Reply(res, HttpStatus(code), code, st.message());
  }

  // The body as a request object of the socket protocol; "id" and "op"
  // default to 1 and `op`, so that {"query":"..."} is an ask.
  static std::variant<Request, DecodeError> Decode(const std::string& body, const char* op) {
    json obj;
    try {
      obj = json::parse(body);
    } catch (const std::exception& e) {
      return DecodeError{nullptr, ErrorCode::kBadJson,
                         std::string("the body is not valid JSON (") + e.what() + ")"};
    }
    if (!obj.is_object())
      return DecodeError{nullptr, ErrorCode::kBadJson,
                         "the body must be a JSON object such as {\"query\":\"member(X,[1])\"}"};
    if (!obj.contains("id")) obj["id"] = 1;
    if (!obj.contains("op")) obj["op"] = op;
    return DecodeRequest(obj.dump());
  }

  void Ask(const httplib::Request& req, httplib::Response& res) {
    auto decoded = Decode(req.body, "ask");
    if (auto* e = std::get_if<DecodeError>(&decoded)) {
      res.status = HttpStatus(e->code);
      res.set_content(ErrorLine(e->id, e->code, e->message), kNdjson);
      return;
    }
    Request& r = std::get<Request>(decoded);
    auto* ask = std::get_if<AskRequest>(&r.body);
    if (ask == nullptr) {
      res.status = 400;
      res.set_content(ErrorLine(r.id, ErrorCode::kUnknownOp,
                                "POST /api/ask takes only asks; tells go to /api/tell"),
                      kNdjson);
      return;
    }
    auto st = std::make_shared<AskStream>();
    uint32_t timeout =
        std::min(ask->timeout_ms.value_or(opt_.default_timeout_ms), opt_.max_timeout_ms);
    AskSpec spec;
    spec.query = std::move(ask->query);
    spec.deadline = Clock::now() + std::chrono::milliseconds(timeout);
    spec.time = ask->time;
    spec.text_format = ask->text_format;
    spec.max_inferences = opt_.max_inferences;
    spec.max_memory_bytes = opt_.max_memory_bytes;
    spec.read_only = !opt_.allow_tell;
    spec.cancel = &st->cancel;
    st->id = r.id;
    st->limit = ask->limit;
    st->deadline = spec.deadline;
    auto cursor = backend_->Ask(spec);
    if (!cursor.ok()) {
      ErrorCode code = ErrorCodeFromStatus(cursor.status(), true);
      res.status = HttpStatus(code);
      res.set_content(ErrorLine(r.id, code, cursor.status().message()), kNdjson);
      return;
    }
    st->cursor = std::move(cursor).value();
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        kNdjson,
        [st](size_t, httplib::DataSink& sink) {
          if (st->finished) {
            sink.done();
            return true;
          }
          std::string buf;
          Bindings b;
          // One chunk per solution: what was found goes out before the search
          // goes on, however long the next solution takes (a Next() cannot be
          // polled, so batching could hold a found solution back).
          while (!st->finished && buf.empty()) {
            if (st->limit != 0 && st->count >= st->limit) {
              AppendDone(st->id, st->count, &buf);
              st->finished = true;
              break;
            }
            if (Clock::now() > st->deadline) {
              AppendError(st->id, ErrorCode::kTimeout,
                          "the query ran past its time limit: narrow the goal or raise timeout_ms",
                          &buf);
              st->finished = true;
              break;
            }
            b.clear();
            auto more = st->cursor->Next(&b);
            if (!more.ok()) {
              AppendError(st->id, ErrorCodeFromStatus(more.status(), true), more.status().message(),
                          &buf);
              st->finished = true;
            } else if (!*more) {
              AppendDone(st->id, st->count, &buf);
              st->finished = true;
            } else {
              ++st->count;
              AppendSolution(st->id, b, &buf);
            }
          }
          if (st->finished) st->cursor.reset();
          if (!sink.write(buf.data(), buf.size())) {
            st->cancel = true;  // the client went away: stop the search
            return false;
          }
          return true;
        },
        [st](bool) {
          st->cancel = true;
          st->cursor.reset();
        });
  }

  void TellOp(const httplib::Request& req, httplib::Response& res) {
    if (!opt_.allow_tell)
      return Reply(res, 403, ErrorCode::kPermissionDenied,
                   "this server is read-only: start it with --http-allow-tell to accept tells");
    auto decoded = Decode(req.body, "tell");
    if (auto* e = std::get_if<DecodeError>(&decoded)) {
      res.status = HttpStatus(e->code);
      res.set_content(ErrorLine(e->id, e->code, e->message), kNdjson);
      return;
    }
    Request& r = std::get<Request>(decoded);
    Result<WriteResult> w = InternalError("unset");
    bool clauses = false;
    {
      // The backend wants its writes one at a time (backend.h).
      std::lock_guard<std::mutex> lock(write_mu_);
      if (auto* t = std::get_if<TellRequest>(&r.body)) {
        clauses = t->clauses.has_value();
        w = backend_->Tell(*t);
      } else if (auto* f = std::get_if<ForgetRequest>(&r.body)) {
        w = backend_->Forget(*f);
      } else if (auto* p = std::get_if<PerceiveRequest>(&r.body)) {
        w = backend_->Perceive(*p);
      } else {
        res.status = 400;
        res.set_content(ErrorLine(r.id, ErrorCode::kUnknownOp,
                                  "POST /api/tell takes tell, forget and perceive requests"),
                        kNdjson);
        return;
      }
    }
    if (!w.ok()) {
      ErrorCode code = ErrorCodeFromStatus(w.status(), clauses);
      res.status = HttpStatus(code);
      res.set_content(ErrorLine(r.id, code, w.status().message()), kNdjson);
      return;
    }
    std::string out;
    json fields = w->extra.is_object() ? w->extra : json::object();
    fields["count"] = w->count;
    AppendDoneFields(r.id, fields, &out);
    res.set_content(out, kNdjson);
  }

  Backend* backend_;
  HttpOptions opt_;
  MapViewLimits limits_;
  httplib::Server http_;
  int port_ = -1;
  std::thread thread_;
  std::mutex stop_mu_, files_mu_, write_mu_;
  std::vector<MapFile> files_;
  PageGlbOptions page_glb_;
  // Map files' bytes by "file PATH" / "page PATH": the stamp read and the value.
  std::mutex cache_mu_;
  std::map<std::string, std::pair<std::string, std::shared_future<Bytes>>> cache_;
  std::mutex prep_mu_;
  std::condition_variable prep_cv_;
  std::vector<std::string> prep_queue_;
  bool prep_stop_ = false;
  std::thread prep_;
};

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HttpServer::~HttpServer() { Stop(); }

Result<std::unique_ptr<HttpServer>> HttpServer::Start(Backend* backend, HttpOptions options) {
  if (backend == nullptr) return InvalidArgumentError("HttpServer::Start needs a backend");
  if (std::string why = options.Validate(); !why.empty()) return InvalidArgumentError(why);
  auto impl = std::make_unique<Impl>(backend, std::move(options));
  SOMKB_RETURN_IF_ERROR(impl->Bind());
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

int HttpServer::port() const { return impl_->port(); }
const std::string& HttpServer::token() const { return impl_->token(); }
std::string HttpServer::url() const { return impl_->url(); }
void HttpServer::Stop() { impl_->Stop(); }

}  // namespace somkb::server
