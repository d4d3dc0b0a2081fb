// SPDX-License-Identifier: BSD-3-Clause
//
// Client: a blocking connection to a `somkb serve` socket (protocol.h), for
// `somkb ask/tell/repl`, the load driver and tests. One request at a time;
// open several clients for parallel asks. Not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/server/protocol.h"

namespace somkb::server {

class Client {
 public:
  // Connects to the server's socket; the error says whether nothing listens there.
  static Result<std::unique_ptr<Client>> Connect(const std::string& socket_path);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Runs an ask; `on_solution` gets each solution object ({"Var": value})
  // as it arrives and returns false to stop reading (the rest is drained).
  // Returns the number of solutions, or the server's error as a Status
  // whose message starts with the wire code ("timeout: ...").
  // Solutions keep the goal's variable order (ordered_json).
  Result<uint64_t> Ask(const AskRequest& ask,
                       const std::function<bool(const nlohmann::ordered_json&)>& on_solution);

  // The same, with each solution handed over as its reply line's text,
  // unparsed ({"id":N,"solution":{...}}): for a client that stores or
  // forwards answers, or reads them its own way (a solution can be a
  // megabyte of pairs). Only done and error lines are parsed.
  Result<uint64_t> AskRaw(const AskRequest& ask,
                          const std::function<bool(std::string_view line)>& on_solution_line);

  // Pull style, for the REPL: BeginAsk, then NextSolution until it returns
  // false (done) or an error. To abandon an ask, destroy the client (the
  // server cancels it) and connect again.
  Status BeginAsk(const AskRequest& ask);
  Result<bool> NextSolution(nlohmann::ordered_json* solution);

  // Sends a request object (an "id" is added) and returns the terminal reply
  // ({"id":..,"done":true,...}), or its error as a Status.
  Result<nlohmann::json> Call(nlohmann::json request);

  // Low level: send raw bytes / read one reply line as JSON.
  Status SendRaw(std::string_view bytes);
  Result<nlohmann::json> ReadReply();
  Result<nlohmann::ordered_json> ReadOrderedReply();

  // Turns an error reply into a Status (code name first in the message).
  static Status ErrorStatus(const nlohmann::json& reply);
  static Status ErrorStatus(const nlohmann::ordered_json& reply) {
    return ErrorStatus(nlohmann::json(reply));
  }

  int fd() const { return fd_; }

 private:
  explicit Client(int fd) : fd_(fd) {}
  Result<std::string> ReadLine();
  int fd_;
  uint64_t next_id_ = 1;
  std::string buf_;
  size_t off_ = 0;
  size_t scanned_ = 0;  // bytes of buf_ from off_ known to hold no '\n'
};

}  // namespace somkb::server
