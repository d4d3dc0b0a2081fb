// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/client.h"

#include <errno.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <exception>

namespace somkb::server {

using nlohmann::json;

Result<std::unique_ptr<Client>> Client::Connect(const std::string& socket_path) {
  sockaddr_un addr{};
  if (socket_path.empty()) return InvalidArgumentError("no socket path: pass --socket PATH");
  if (socket_path.size() >= sizeof addr.sun_path)
    return InvalidArgumentError("socket path '" + socket_path + "' is too long");
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return IOError(std::string("socket: ") + std::strerror(errno));
  while (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno == EINTR) continue;
    int e = errno;
    close(fd);
    if (e == ENOENT || e == ECONNREFUSED)
      return NotFoundError("no somkb server listens on '" + socket_path + "' (" + std::strerror(e) +
                           "): start one with 'somkb --kb FILE.db serve --socket " + socket_path +
                           "'");
    if (e == EACCES)
      return PermissionDeniedError("no permission to connect to '" + socket_path +
                                   "': the server runs as another user");
    return IOError("cannot connect to '" + socket_path + "': " + std::strerror(e));
  }
  return std::unique_ptr<Client>(new Client(fd));
}

Client::~Client() {
  if (fd_ >= 0) close(fd_);
}

Status Client::SendRaw(std::string_view bytes) {
  while (!bytes.empty()) {
    ssize_t n = send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return IOError(std::string("the server closed the connection (") + std::strerror(errno) +
                     ")");
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return Status::Ok();
}

Result<std::string> Client::ReadLine() {
  for (;;) {
    // Only what arrived since the last look is searched: a reply line of a
    // megabyte comes in many reads.
    size_t nl = buf_.find('\n', off_ + scanned_);
    if (nl != std::string::npos) {
      std::string line = buf_.substr(off_, nl - off_);
      off_ = nl + 1;
      scanned_ = 0;
      if (off_ == buf_.size()) {
        buf_.clear();
        off_ = 0;
      }
      return line;
    }
    if (off_ > 0) {
      buf_.erase(0, off_);
      off_ = 0;
    }
    scanned_ = buf_.size();
    char tmp[1 << 16];
    ssize_t n = recv(fd_, tmp, sizeof tmp, 0);
    if (n > 0) {
      buf_.append(tmp, static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) return IOError("the server closed the connection before answering");
    return IOError(std::string("reading from the server: ") + std::strerror(errno));
  }
}

Result<json> Client::ReadReply() {
  SOMKB_ASSIGN_OR_RETURN(std::string line, ReadLine());
  try {
    return json::parse(line);
  } catch (const std::exception& e) {
    return InternalError(std::string("the server sent a line that is not JSON: ") + e.what());
  }
}

Result<nlohmann::ordered_json> Client::ReadOrderedReply() {
  SOMKB_ASSIGN_OR_RETURN(std::string line, ReadLine());
  try {
    return nlohmann::ordered_json::parse(line);
  } catch (const std::exception& e) {
    return InternalError(std::string("the server sent a line that is not JSON: ") + e.what());
  }
}

Status Client::ErrorStatus(const json& reply) {
  const json& err = reply["error"];
  std::string code = err.is_object() && err.contains("code") && err["code"].is_string()
                         ? err["code"].get<std::string>()
                         : "internal";
  std::string msg = err.is_object() && err.contains("message") && err["message"].is_string()
                        ? err["message"].get<std::string>()
                        : reply.dump();
  return StatusFromError(ErrorCodeFromName(code), msg);
}

Status Client::BeginAsk(const AskRequest& ask) { return SendRaw(EncodeAsk(next_id_++, ask)); }

Result<bool> Client::NextSolution(nlohmann::ordered_json* solution) {
  for (;;) {
    SOMKB_ASSIGN_OR_RETURN(nlohmann::ordered_json reply, ReadOrderedReply());
    if (!reply.is_object()) return InternalError("the server sent a reply that is not an object");
    if (reply.contains("solution")) {
      *solution = std::move(reply["solution"]);
      return true;
    }
    if (reply.contains("error")) return ErrorStatus(reply);
    if (reply.contains("done")) return false;
  }
}

Result<uint64_t> Client::Ask(
    const AskRequest& ask, const std::function<bool(const nlohmann::ordered_json&)>& on_solution) {
  uint64_t id = next_id_++;
  SOMKB_RETURN_IF_ERROR(SendRaw(EncodeAsk(id, ask)));
  bool want = true;
  uint64_t seen = 0;
  for (;;) {
    SOMKB_ASSIGN_OR_RETURN(nlohmann::ordered_json reply, ReadOrderedReply());
    if (!reply.is_object()) return InternalError("the server sent a reply that is not an object");
    if (reply.contains("solution")) {
      ++seen;
      if (want) want = on_solution(reply["solution"]);
      continue;
    }
    if (reply.contains("error")) return ErrorStatus(reply);
    if (reply.contains("done")) return reply.value("count", seen);
  }
}

Result<uint64_t> Client::AskRaw(const AskRequest& ask,
                                const std::function<bool(std::string_view)>& on_solution_line) {
  uint64_t id = next_id_++;
  SOMKB_RETURN_IF_ERROR(SendRaw(EncodeAsk(id, ask)));
  // The server writes a solution line's start this way (AppendSolutionStart).
  std::string start;
  AppendSolutionStart(json(id), &start);
  bool want = true;
  uint64_t seen = 0;
  for (;;) {
    SOMKB_ASSIGN_OR_RETURN(std::string line, ReadLine());
    if (line.compare(0, start.size(), start) == 0) {
      ++seen;
      if (want) want = on_solution_line(line);
      continue;
    }
    json reply;
    try {
      reply = json::parse(line);
    } catch (const std::exception& e) {
      return InternalError(std::string("the server sent a line that is not JSON: ") + e.what());
    }
    if (!reply.is_object()) return InternalError("the server sent a reply that is not an object");
    if (reply.contains("error")) return ErrorStatus(reply);
    if (reply.contains("done")) return reply.value("count", seen);
  }
}

Result<json> Client::Call(json request) {
  uint64_t id = next_id_++;
  request["id"] = id;
  std::string line = request.dump(-1, ' ', false, json::error_handler_t::replace);
  line.push_back('\n');
  SOMKB_RETURN_IF_ERROR(SendRaw(line));
  for (;;) {
    SOMKB_ASSIGN_OR_RETURN(json reply, ReadReply());
    if (!reply.is_object()) return InternalError("the server sent a reply that is not an object");
    if (reply.contains("error")) return ErrorStatus(reply);
    if (reply.contains("done")) return reply;
  }
}

}  // namespace somkb::server
