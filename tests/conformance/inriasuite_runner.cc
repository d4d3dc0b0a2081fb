// SPDX-License-Identifier: BSD-3-Clause
#include "conformance/inriasuite_runner.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <utility>

#include "somkb/engine/engine.h"

namespace somkb::conformance {
namespace {

bool IsSymbolChar(char ch) {
  return std::string_view("#$&*+-./:<=>?@^~\\").find(ch) != std::string_view::npos;
}

bool IsAlnum(char ch) {
  return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
         ch == '_';
}

bool IsLayout(char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r'; }

std::string Trim(std::string s) {
  size_t b = 0, e = s.size();
  while (b < e && IsLayout(s[b])) ++b;
  while (e > b && IsLayout(s[e - 1])) --e;
  return s.substr(b, e - b);
}

Result<std::string> ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::filesystem::path DriverPath() {
  return std::filesystem::path(SOMKB_SOURCE_DIR) / "tests" / "conformance" / "inriasuite_driver.pl";
}

}  // namespace

std::vector<std::string> SplitClauses(std::string_view t) {
  std::vector<std::string> out;
  std::string cur;
  size_t i = 0;
  auto flush = [&] {
    std::string s = Trim(cur);
    if (!s.empty()) out.push_back(std::move(s));
    cur.clear();
  };
  while (i < t.size()) {
    char ch = t[i];
    if (ch == '%') {
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    if (ch == '/' && i + 1 < t.size() && t[i + 1] == '*') {
      size_t end = t.find("*/", i + 2);
      i = end == std::string_view::npos ? t.size() : end + 2;
      cur += ' ';
      continue;
    }
    if (ch == '\'' || ch == '"' || ch == '`') {
      // Quoted item: doubled quote or backslash escape stays inside.
      cur += ch;
      ++i;
      while (i < t.size()) {
        char q = t[i];
        cur += q;
        ++i;
        if (q == '\\' && i < t.size()) {
          // \xHH\ and \NNN\ escapes run to the next backslash.
          if (t[i] == 'x' || (t[i] >= '0' && t[i] <= '7')) {
            while (i < t.size() && t[i] != '\\' && t[i] != ch) cur += t[i++];
            if (i < t.size() && t[i] == '\\') cur += t[i++];
          } else {
            cur += t[i++];
          }
          continue;
        }
        if (q == ch) {
          if (i < t.size() && t[i] == ch) {
            cur += t[i++];
            continue;
          }
          break;
        }
      }
      continue;
    }
    if (ch == '0' && i + 1 < t.size() && t[i + 1] == '\'' && (i == 0 || !IsAlnum(t[i - 1]))) {
      // 0'c character code literal.
      cur.append(t.substr(i, 2));
      i += 2;
      if (i < t.size()) {
        if (t[i] == '\\' && i + 1 < t.size()) {
          cur.append(t.substr(i, 2));
          i += 2;
        } else if (t[i] == '\'' && i + 1 < t.size() && t[i + 1] == '\'') {
          cur.append(t.substr(i, 2));
          i += 2;
        } else {
          cur += t[i++];
        }
      }
      continue;
    }
    if (ch == '.' && (i + 1 >= t.size() || IsLayout(t[i + 1]) || t[i + 1] == '%') &&
        (cur.empty() || !IsSymbolChar(cur.back()))) {
      flush();
      ++i;
      continue;
    }
    cur += ch;
    ++i;
  }
  flush();
  return out;
}

const std::map<std::string, std::string>& SkippedFiles() {
  static const std::map<std::string, std::string> skipped = {
      {"halt", "halt/0,1 end the process (the suite marks them documentation only)"},
      {"file_manip", "needs stream I/O (seek/2, at/2, get_char/2 on files)"},
      {"current_input", "stream I/O (current_input/1)"},
      {"current_output", "stream I/O (current_output/1)"},
  };
  return skipped;
}

Result<std::vector<VectorResult>> RunSuiteFile(const std::filesystem::path& file) {
  SOMKB_ASSIGN_OR_RETURN(std::string text, ReadFile(file));
  const std::string name = file.filename().string();
  std::vector<std::string> clauses = SplitClauses(text);
  std::vector<VectorResult> results;
  auto skip = SkippedFiles().find(name);
  if (skip != SkippedFiles().end()) {
    for (size_t k = 0; k < clauses.size(); ++k) {
      results.push_back(
          {name, static_cast<int>(k + 1), clauses[k], VectorResult::Outcome::kSkip, skip->second});
    }
    return results;
  }
  SOMKB_ASSIGN_OR_RETURN(std::string driver, ReadFile(DriverPath()));
  SOMKB_ASSIGN_OR_RETURN(std::unique_ptr<engine::Engine> engine, engine::Engine::Create());
  Status st = engine->ConsultText(driver, DriverPath().string());
  if (!st.ok()) return st.WithContext("consulting the conformance driver");
  for (size_t k = 0; k < clauses.size(); ++k) {
    VectorResult r{name, static_cast<int>(k + 1), clauses[k], VectorResult::Outcome::kFail, ""};
    std::ostringstream sink;  // vectors such as call/1's write(3) print
    engine::QueryOptions opts;
    opts.limits.max_inferences = 5'000'000;
    opts.limits.timeout = std::chrono::milliseconds(5000);
    opts.output = &sink;
    opts.bindings.emplace_back("Text", engine::OwnedTerm::Atom(clauses[k]));
    Result<engine::Query> q = engine->StartQuery("'$conf_vector'(Text, Result)", std::move(opts));
    if (!q.ok()) {
      r.detail = "driver query rejected: " + q.status().ToString();
      results.push_back(std::move(r));
      continue;
    }
    Result<bool> more = q->Next();
    if (!more.ok()) {
      r.detail = "raised out of the driver: " + more.status().message();
    } else if (!*more) {
      r.detail = "the driver failed";
    } else {
      engine::TermRef res = q->value("Result");
      if (res.IsAtom() && res.AtomText() == "pass") {
        r.outcome = VectorResult::Outcome::kPass;
      } else if (res.IsCompound() && res.Name() == "skip") {
        r.outcome = VectorResult::Outcome::kSkip;
        r.detail = res.Arg(0).ToString();
      } else {
        r.detail = res.ToString();
      }
    }
    results.push_back(std::move(r));
  }
  return results;
}

Result<std::vector<std::filesystem::path>> SuiteFiles(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) return NotFoundError("cannot list " + dir.string() + ": " + ec.message());
  std::vector<std::filesystem::path> files;
  for (const auto& e : it) {
    if (!e.is_regular_file()) continue;
    std::string n = e.path().filename().string();
    if (n == "LICENSE-NOTE.txt" || n.empty() || n[0] == '.') continue;
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

Result<std::map<std::string, std::string>> ReadKnownFailures(const std::filesystem::path& path) {
  SOMKB_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  std::map<std::string, std::string> known;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = Trim(line);
    if (line.empty()) continue;
    size_t sp = line.find_first_of(" \t");
    std::string key = line.substr(0, sp);
    std::string reason = sp == std::string::npos ? "" : Trim(line.substr(sp));
    size_t colon = key.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == key.size() || reason.empty()) {
      return InvalidArgumentError(path.string() + ":" + std::to_string(lineno) +
                                  ": expected 'file:index reason', got '" + line +
                                  "'; give each known failure its vector key and a reason");
    }
    known[key] = reason;
  }
  return known;
}

}  // namespace somkb::conformance
