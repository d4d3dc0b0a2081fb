// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/repl.h"

#include <readline/history.h>
#include <readline/readline.h>
#include <termios.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"

namespace somkb::server {

using nlohmann::ordered_json;

std::string SolutionText(const ordered_json& sol) {
  if (sol.empty()) return "true";
  std::string out;
  for (auto it = sol.begin(); it != sol.end(); ++it) {
    if (!out.empty()) out += ",\n";
    out += it.key() + " = " +
           (it.value().is_string() ? it.value().get<std::string>() : it.value().dump());
  }
  return out;
}

LocalReplSession::LocalReplSession(reason::KnowledgeBase* kb) : kb_(kb) {}
LocalReplSession::~LocalReplSession() = default;

Status LocalReplSession::Start(const std::string& goal) {
  reason::AskOptions o;
  o.timeout = std::chrono::minutes(10);
  o.output = [](std::string_view s) { std::cout << s << std::flush; };
  SOMKB_ASSIGN_OR_RETURN(answers_, kb_->Ask(goal, o));
  return Status::Ok();
}

Result<bool> LocalReplSession::Next(std::string* text) {
  reason::Solution s;
  SOMKB_ASSIGN_OR_RETURN(bool more, answers_->Next(&s));
  if (more) *text = s.ToText();
  return more;
}

void LocalReplSession::Stop() { answers_.reset(); }

RemoteReplSession::RemoteReplSession(std::string socket_path) : socket_(std::move(socket_path)) {}
RemoteReplSession::~RemoteReplSession() = default;

Status RemoteReplSession::Start(const std::string& goal) {
  SOMKB_ASSIGN_OR_RETURN(client_, Client::Connect(socket_));
  AskRequest r;
  r.query = goal;
  r.timeout_ms = 600'000;
  r.text_format = true;
  return client_->BeginAsk(r);
}

Result<bool> RemoteReplSession::Next(std::string* text) {
  ordered_json sol;
  SOMKB_ASSIGN_OR_RETURN(bool more, client_->NextSolution(&sol));
  if (more) *text = SolutionText(sol);
  return more;
}

void RemoteReplSession::Stop() { client_.reset(); }

bool ClauseComplete(const std::string& text) {
  char quote = 0;
  bool line_comment = false, block_comment = false;
  bool ended = false;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (line_comment) {
      if (c == '\n') line_comment = false;
      continue;
    }
    if (block_comment) {
      if (c == '*' && i + 1 < text.size() && text[i + 1] == '/') {
        block_comment = false;
        ++i;
      }
      continue;
    }
    if (quote != 0) {
      if (c == '\\') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (c == '%') {
      line_comment = true;
      continue;
    }
    if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      block_comment = true;
      ++i;
      continue;
    }
    ended = false;
    if (c == '\'' || c == '"' || c == '`') {
      // 0'c is a character code, not a quote.
      if (!(c == '\'' && i > 0 && text[i - 1] == '0')) quote = c;
      continue;
    }
    if (c == '.') {
      bool prev_sym = i > 0 && std::strchr("+-*/\\^<>=~:.?@#&$", text[i - 1]) != nullptr;
      bool next_sym =
          i + 1 < text.size() && std::strchr("+-*/\\^<>=~:.?@#&$", text[i + 1]) != nullptr;
      bool next_end = i + 1 == text.size() ||
                      std::isspace(static_cast<unsigned char>(text[i + 1])) || text[i + 1] == '%';
      if (!prev_sym && !next_sym && next_end) ended = true;
    }
  }
  return ended && quote == 0 && !block_comment;
}

namespace {

// One key from the terminal without Enter (as swipl's top level), or the
// first character of a line otherwise ('\n' for an empty line).
int ReadAction(std::istream& in, bool tty) {
  if (tty) {
    termios old{}, raw{};
    tcgetattr(STDIN_FILENO, &old);
    raw = old;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 1;
    raw.c_cc[VTIME] = 0;
    tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    unsigned char ch = 0;
    ssize_t n = read(STDIN_FILENO, &ch, 1);
    tcsetattr(STDIN_FILENO, TCSANOW, &old);
    return n == 1 ? ch : EOF;
  }
  std::string line;
  if (!std::getline(in, line)) return EOF;
  auto p = line.find_first_not_of(" \t\r");
  return p == std::string::npos ? '\n' : line[p];
}

std::string HistoryPath() {
  const char* home = std::getenv("HOME");
  return home != nullptr ? std::string(home) + "/.somkb_history" : std::string();
}

}  // namespace

int RunRepl(ReplSession& session, const ReplOptions& options) {
  std::istream& in = options.in != nullptr ? *options.in : std::cin;
  std::ostream& out = options.out != nullptr ? *options.out : std::cout;
  const bool tty = options.in == nullptr && isatty(STDIN_FILENO);
  const std::string history = tty ? HistoryPath() : std::string();
  if (!history.empty()) read_history(history.c_str());
  auto save = [&] {
    if (!history.empty()) write_history(history.c_str());
  };
  if (!options.quiet && tty)
    out << "somkb top level: a goal ends with '.'; after a solution ';' gives the next, "
           "'.' or Enter stops; Ctrl-D or halt. quits.\n";
  for (;;) {
    std::string goal;
    for (;;) {
      std::string line;
      if (tty) {
        char* l = readline(goal.empty() ? "?- " : "|    ");
        if (l == nullptr) {
          out << "\n";
          save();
          return 0;
        }
        line = l;
        std::free(l);
      } else if (!std::getline(in, line)) {
        save();
        return 0;
      }
      if (goal.empty() && line.find_first_not_of(" \t\r") == std::string::npos) continue;
      goal += goal.empty() ? line : "\n" + line;
      if (ClauseComplete(goal)) break;
    }
    if (tty) add_history(goal.c_str());
    std::string trimmed = goal;
    while (!trimmed.empty() && std::isspace(static_cast<unsigned char>(trimmed.back())))
      trimmed.pop_back();
    if (trimmed == "halt.") {
      save();
      return 0;
    }
    Status st = session.Start(goal);
    if (!st.ok()) {
      out << "ERROR: " << st.message() << "\n\n";
      continue;
    }
    std::string current, next;
    auto first = session.Next(&current);
    if (!first.ok()) {
      out << "ERROR: " << first.status().message() << "\n\n";
      session.Stop();
      continue;
    }
    if (!*first) {
      out << "false.\n\n";
      session.Stop();
      continue;
    }
    for (;;) {
      // Look ahead so the last solution ends in '.' without a prompt.
      auto more = session.Next(&next);
      if (!more.ok() || !*more) {
        out << current << ".\n\n";
        if (!more.ok()) out << "ERROR: " << more.status().message() << "\n\n";
        break;
      }
      out << current << " " << std::flush;
      int key = ReadAction(in, tty);
      if (key == ';' || key == 'n' || key == 'r' || key == ' ' || key == '\t') {
        out << ";\n";
        std::swap(current, next);
        continue;
      }
      out << ".\n\n";
      break;
    }
    out.flush();
    session.Stop();
  }
}

}  // namespace somkb::server
