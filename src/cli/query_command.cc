// SPDX-License-Identifier: BSD-3-Clause
//
// somkb [--kb FILE.db] query 'GOAL' [-c RULES.pl]... [--format text|json]
//       [--limit N] [--time T] [--timeout SECONDS]
// One-shot queries without a server. Text output is swipl's top level:
// "X = a,\nY = b ;" per solution, the last one ending in ".", "false." when
// there is none. JSON: one object per solution per line. Exit 0 with a
// solution, 1 with none, 2 on an error (on stderr, naming the position).
// Without --kb the query runs on a fresh in-memory KB (ontology + rules).
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "somkb/reason/knowledge_base.h"

namespace somkb::cli {
namespace {

struct QueryArgs {
  std::string goal;
  std::vector<std::string> consult;
  std::string format = "text";
  std::size_t limit = 0;
  std::string time;
  double timeout_s = 60;
};

bool ParseTime(const std::string& text, double* out) {
  std::string s = text;
  if (auto pos = s.rfind("timepoint_"); pos != std::string::npos) s = s.substr(pos + 10);
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(*out);
}

int RunQuery(const CliContext& ctx, const QueryArgs& args) {
  Result<std::unique_ptr<reason::KnowledgeBase>> kb =
      ctx.kb_path.empty() ? reason::KnowledgeBase::OpenMemory()
                          : reason::KnowledgeBase::Open(ctx.kb_path);
  if (!kb.ok()) return Fail(kb.status().message());
  for (const std::string& file : args.consult) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return Fail("cannot read rules file " + file + "; check the path given to -c");
    std::stringstream text;
    text << in.rdbuf();
    Status st = (*kb)->Consult(text.str(), file);
    if (!st.ok()) return Fail(st.message());
  }
  reason::AskOptions options;
  // The query runs in a process of its own: its program changes (assert,
  // consult, op/3) are seen by no other client and end with it, as in swipl
  // -g. The server isolates every ask instead.
  options.isolated = false;
  options.limit = args.limit;
  options.timeout = std::chrono::milliseconds(static_cast<int64_t>(args.timeout_s * 1000));
  if (!args.time.empty()) {
    double t = 0;
    if (!ParseTime(args.time, &t)) {
      return Fail(
          "--time '" + args.time +
          "' is not a time; give seconds since the epoch (e.g. 1700000600) or timepoint_<seconds>");
    }
    options.time = t;
  }
  options.output = [](std::string_view s) { std::cout << s; };
  auto answers = (*kb)->Ask(args.goal, options);
  if (!answers.ok()) return Fail("in goal: " + answers.status().message());
  const bool json = args.format == "json";
  reason::Solution current, next;
  auto first = (*answers)->Next(&current);
  if (!first.ok()) return Fail(first.status().message());
  if (!*first) {
    if (!json) std::cout << "false.\n";
    return 1;
  }
  while (true) {
    auto more = (*answers)->Next(&next);
    if (json) {
      std::cout << current.ToJson() << "\n";
    } else {
      const bool last = !more.ok() || !*more;
      std::cout << current.ToText() << (last ? ".\n" : " ;\n");
    }
    std::cout.flush();
    if (!more.ok()) return Fail(more.status().message());
    if (!*more) return 0;
    std::swap(current, next);
  }
}

}  // namespace

void RegisterQueryCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<QueryArgs>();
  CLI::App* cmd = app.add_subcommand(
      "query", "Answer one Prolog goal on the KB (e.g. \"rdf_has(knowrob:'Cup67', rdf:type, C)\")");
  cmd->add_option("goal", args->goal, "The goal, as Prolog text (final '.' optional)")->required();
  cmd->add_option("-c,--consult", args->consult,
                  "Prolog rules to consult for this query (not stored)");
  cmd->add_option("--format", args->format, "Output format")
      ->check(CLI::IsMember({"text", "json"}));
  cmd->add_option("--limit", args->limit, "At most N solutions (0: all)");
  cmd->add_option(
      "--time", args->time,
      "Reference time of holds/1 and computed relations (seconds or timepoint_<seconds>)");
  cmd->add_option("--timeout", args->timeout_s, "Wall-time limit in seconds (default 60)");
  cmd->callback([&ctx, args] { ctx.run = [&ctx, args] { return RunQuery(ctx, *args); }; });
}

}  // namespace somkb::cli
