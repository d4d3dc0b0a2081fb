// SPDX-License-Identifier: BSD-3-Clause
//
// The interactive top level of `somkb repl`, in the manner of swipl's: goals
// may span lines until the clause ends with '.'; after each solution ';' (or
// n, r, space, tab) asks for the next one and '.' or Enter stops; line
// editing and history (~/.somkb_history) through readline on a terminal.
// Solutions come from a ReplSession: the local KB or a server.
#pragma once

#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "somkb/base/result.h"
#include "somkb/base/status.h"

namespace somkb::reason {
class KnowledgeBase;
class Answers;
}  // namespace somkb::reason

namespace somkb::server {

class Client;

// Where the REPL's solutions come from.
class ReplSession {
 public:
  virtual ~ReplSession() = default;
  // Starts a goal (syntax errors are reported here).
  virtual Status Start(const std::string& goal) = 0;
  // The next solution as top-level text ("X = a,\nY = b"); false when none are left.
  virtual Result<bool> Next(std::string* text) = 0;
  // Abandons the current goal.
  virtual void Stop() = 0;
};

// Queries a KnowledgeBase in this process (`somkb --kb FILE.db repl`).
class LocalReplSession : public ReplSession {
 public:
  explicit LocalReplSession(reason::KnowledgeBase* kb);
  ~LocalReplSession() override;
  Status Start(const std::string& goal) override;
  Result<bool> Next(std::string* text) override;
  void Stop() override;

 private:
  reason::KnowledgeBase* kb_;
  std::unique_ptr<reason::Answers> answers_;
};

// Queries a server (`somkb repl --socket PATH`), one connection per goal so
// that abandoning a goal cancels it on the server.
class RemoteReplSession : public ReplSession {
 public:
  explicit RemoteReplSession(std::string socket_path);
  ~RemoteReplSession() override;
  Status Start(const std::string& goal) override;
  Result<bool> Next(std::string* text) override;
  void Stop() override;

 private:
  std::string socket_;
  std::unique_ptr<Client> client_;
};

struct ReplOptions {
  bool quiet = false;  // no banner
  // Input and output; when `in` is not std::cin (or stdin is not a terminal),
  // lines are read plainly and one line answers each solution prompt.
  std::istream* in = nullptr;   // default std::cin
  std::ostream* out = nullptr;  // default std::cout
};

// Runs the top level until end of input or `halt.`; returns the exit code 0.
int RunRepl(ReplSession& session, const ReplOptions& options);

// True when `text` ends a clause: a final '.' followed by end or space, not
// inside quotes or a comment and not part of a symbol atom such as '=..'.
bool ClauseComplete(const std::string& text);

// "X = a,\nY = b" from a solution in the protocol's text format.
std::string SolutionText(const nlohmann::ordered_json& solution);

}  // namespace somkb::server
