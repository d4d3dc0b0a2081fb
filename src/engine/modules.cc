// SPDX-License-Identifier: BSD-3-Clause
#include "engine/modules.h"

#include <array>
#include <filesystem>
#include <system_error>

namespace somkb::engine::internal {
namespace {

// Text of a path spec: 'semweb/rdf_db', semweb/rdf_db or "x" all read as
// "semweb/rdf_db" / "x"; empty when the term is not a path.
std::string PathText(TermRef t) {
  if (t.IsAtom()) return std::string(t.AtomText());
  if (t.IsString()) return t.StringValue();
  if (t.IsCompound() && t.Name() == "/" && t.Arity() == 2) {
    std::string a = PathText(t.Arg(0)), b = PathText(t.Arg(1));
    if (a.empty() || b.empty()) return "";
    return a + "/" + b;
  }
  return "";
}

// A Prolog source file for `base`: base itself or with .pl (SWI's
// prolog_file_type); empty when neither is a regular file.
std::string Existing(const std::filesystem::path& base) {
  std::error_code ec;
  for (const std::string& ext : {std::string(".pl"), std::string()}) {
    std::filesystem::path p = base;
    if (!ext.empty()) p += ext;
    if (std::filesystem::is_regular_file(p, ec)) {
      std::filesystem::path abs = std::filesystem::weakly_canonical(p, ec);
      return ec ? p.string() : abs.string();
    }
  }
  return "";
}

// The solutions of a one-variable goal, as atoms (others skipped).
std::vector<std::string> Atoms(Engine* engine, std::string_view goal) {
  std::vector<std::string> out;
  auto q = engine->StartQuery(goal);
  if (!q.ok()) return out;
  while (true) {
    Result<bool> r = q->Next();
    if (!r.ok() || !*r) break;
    std::string text = PathText(q->value(0));
    if (!text.empty()) out.push_back(text);
  }
  return out;
}

}  // namespace

std::vector<std::string>& ConsultStack() {
  thread_local std::vector<std::string> stack;
  return stack;
}

const std::any*& ConsultContext() {
  thread_local const std::any* context = nullptr;
  return context;
}

bool IsBuiltinLibrary(std::string_view name) {
  if (name.size() > 3 && name.substr(name.size() - 3) == ".pl") name.remove_suffix(3);
  if (name.rfind("semweb/", 0) == 0 || name.rfind("http/", 0) == 0 ||
      name.rfind("dialect/", 0) == 0 || name.rfind("clp/", 0) == 0)
    return true;
  static constexpr std::array<std::string_view, 47> kNames = {"lists",        "apply",
                                                              "plunit",       "readutil",
                                                              "debug",        "error",
                                                              "option",       "pairs",
                                                              "aggregate",    "ordsets",
                                                              "ugraphs",      "strings",
                                                              "sort",         "random",
                                                              "process",      "date",
                                                              "url",          "uri",
                                                              "thread",       "system",
                                                              "terms",        "occurs",
                                                              "gensym",       "apply_macros",
                                                              "yall",         "solution_sequences",
                                                              "assoc",        "sgml",
                                                              "utf8",         "listing",
                                                              "prolog_stack", "ansi_term",
                                                              "operators",    "backcomp",
                                                              "charsio",      "codesio",
                                                              "ctypes",       "edinburgh",
                                                              "when",         "nb_set",
                                                              "shell",        "quintus",
                                                              "filesex",      "statistics",
                                                              "crypt",        "md5",
                                                              "base64"};
  for (std::string_view n : kNames)
    if (n == name) return true;
  return false;
}

ResolvedSource ResolveSource(Engine* engine, TermRef spec) {
  ResolvedSource r;
  const std::vector<std::string>& stack = ConsultStack();
  std::filesystem::path here = stack.empty() ? std::filesystem::current_path()
                                             : std::filesystem::path(stack.back()).parent_path();
  std::vector<std::filesystem::path> dirs;
  std::string rel;
  if (spec.IsCompound() && spec.Arity() == 1) {
    std::string alias(spec.Name());
    rel = PathText(spec.Arg(0));
    if (rel.empty()) return r;
    if (alias == "library" && IsBuiltinLibrary(rel)) {
      r.kind = ResolvedSource::Kind::kBuiltin;
      return r;
    }
    std::string goal =
        alias == "library" ? "library_directory(D)" : "file_search_path(" + alias + ", D)";
    for (const std::string& d : Atoms(engine, goal)) dirs.emplace_back(d);
  } else {
    rel = PathText(spec);
    if (rel.empty()) return r;
    std::filesystem::path p(rel);
    dirs.push_back(p.is_absolute() ? std::filesystem::path() : here);
  }
  for (const auto& d : dirs) {
    std::string found = Existing(d.empty() ? std::filesystem::path(rel) : d / rel);
    if (!found.empty()) {
      r.kind = ResolvedSource::Kind::kFile;
      r.path = found;
      return r;
    }
  }
  return r;
}

}  // namespace somkb::engine::internal
