// SPDX-License-Identifier: BSD-3-Clause
//
// HttpServer: the web face of `somkb serve --http HOST:PORT` (cpp-httplib):
// the map page and its three.js assets built into the binary (web_assets.h),
// the map's mesh or cloud file, the objects to draw and asks in the socket
// protocol's JSON (protocol.h), answered with the same JSON lines, streamed.
//
// Endpoints
//   GET  /                      the page (and /assets/...: its scripts)
//   GET  /api/map               map_view.h MapSummary: maps, files, perception times
//   GET  /api/objects[?time=T]  map_view.h MapObjects at T (seconds; default now)
//   GET  /map/files/N           the Nth file of /api/map (only files the KB names)
//   GET  /map/files/N/page.glb  a .glb's lighter copy for the page (page_glb.h; its
//                               "page_url" in /api/map), made once per file version
//   POST /api/ask               body: an ask request object ("op" and "id" optional);
//                               reply: application/x-ndjson, one solution line each,
//                               then the done or error line (HTTP 400 when the
//                               request or goal is bad before any solution)
//   POST /api/tell              tell/forget/perceive requests, only with allow_tell
//   GET  /api/stats             the backend's stats
//
// Security: loopback (127.0.0.0/8, ::1, localhost) by default, and then the
// Host header must name the loopback too (no DNS rebinding). Another address
// needs allow_remote and a token, which every request must carry (as
// "Authorization: Bearer T", the cookie somkb_token set when the page is
// opened with ?token=T, or ?token=T). POSTs need Content-Type application/json
// and a same-origin Origin (no cross-site forms). Asks are read-only
// (AskSpec::read_only) unless allow_tell.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/server/backend.h"

namespace somkb::server {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 0;               // 0: any free port (see HttpServer::port())
  bool allow_remote = false;  // required to bind a non-loopback address
  std::string token;          // required from clients when set; generated for remote hosts
  bool allow_tell = false;    // POST /api/tell and asks that change the KB
  std::string base_dir;       // relative map file paths not found from the cwd are tried here
  size_t threads = 16;        // HTTP worker threads (keep-alive connections hold one each)
  size_t max_body_bytes = 16u << 20;
  uint32_t default_timeout_ms = 10'000;
  uint32_t max_timeout_ms = 600'000;
  uint64_t max_inferences = 0;
  uint64_t max_memory_bytes = 0;
  size_t page_max_texels = size_t{1} << 20;  // a texture's texels at most in page.glb

  // Empty when usable, else what is wrong and how to fix it.
  std::string Validate() const;
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackHost(const std::string& host);

class HttpServer {
 public:
  // Binds and starts serving in a background thread; the backend must outlive
  // the server. Fails (with what to do) when the address is taken or refused.
  static Result<std::unique_ptr<HttpServer>> Start(Backend* backend, HttpOptions options);
  ~HttpServer();  // stops
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;
  const std::string& token() const;
  // http://HOST:PORT/ (with ?token=T when a token is needed): what to open.
  std::string url() const;
  // Stops accepting and waits for the listener; idempotent.
  void Stop();

  class Impl;

 private:
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace somkb::server
