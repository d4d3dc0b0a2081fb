// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb prolog [-c FILE]... [-g GOAL]... [-t GOAL] [FILE]...`: the engine as
// `swipl -q` runs it. Files are consulted, goals run in order, output goes
// to stdout, warnings and errors to stderr in SWI-Prolog's words.
// Exit status as swipl's: the halt/1 code; 1 when a -g goal fails; 2 when a
// -g goal raises; 1 when a file to consult does not exist (before any goal
// runs); the toplevel's result otherwise. tests/engine/prolog_cli_test.sh
// checks these against what swipl 9 does.
#include <cctype>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "somkb/engine/engine.h"

namespace somkb::cli {
namespace {

struct PrologArgs {
  std::vector<std::string> consult;
  std::vector<std::string> goals;
  std::string toplevel;
  std::vector<std::string> files;
};

void PrintDiagnostics(const std::vector<engine::Diagnostic>& diags) {
  for (const engine::Diagnostic& d : diags) {
    const char* tag = d.severity == engine::Diagnostic::Severity::kError ? "ERROR" : "Warning";
    if (d.message.rfind("syntax error: ", 0) == 0) {
      std::string msg = d.message.substr(14);
      if (!msg.empty())
        msg[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(msg[0])));
      std::cerr << "ERROR: " << d.location.file << ":" << d.location.line << ":"
                << d.location.column << ": Syntax error: " << msg << "\n";
      continue;
    }
    std::cerr << tag << ": " << d.location.file << ":" << d.location.line << ":\n"
              << tag << ":    " << d.message << "\n";
  }
}

// `f` as writeq/1 prints an atom: bare when it is a plain lower-case name.
std::string QuotedAtom(const std::string& f) {
  bool plain = !f.empty() && std::islower(static_cast<unsigned char>(f[0]));
  for (char c : f) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (plain) return f;
  std::string out = "'";
  for (char c : f) {
    if (c == '\'' || c == '\\') out += '\\';
    out += c;
  }
  return out + "'";
}

// Runs one goal: 0 success, 1 failure, 2 exception; sets *halt on halt/0,1.
int RunGoal(engine::Engine& engine, const std::string& goal, const std::string& label, int* halt) {
  auto q = engine.StartQuery(goal);
  if (!q.ok()) {
    std::cerr << "ERROR: " << label << goal << ": " << q.status().message() << "\n";
    return 2;
  }
  Result<bool> r = q->Next();
  std::cout.flush();
  if (q->halt_code()) {
    *halt = *q->halt_code();
    return 0;
  }
  if (!r.ok()) {
    std::cerr << "ERROR: " << label << goal << ": " << engine::Engine::DescribeError(q->exception())
              << "\n";
    return 2;
  }
  return *r ? 0 : 1;
}

// A minimal interactive toplevel: reads goals from stdin, prints bindings.
int Toplevel(engine::Engine& engine) {
  std::string text, line;
  while (std::getline(std::cin, line)) {
    text += line + "\n";
    size_t end = text.find_last_not_of(" \t\r\n");
    if (end == std::string::npos || text[end] != '.') continue;
    std::string goal = text.substr(0, end);
    text.clear();
    auto q = engine.StartQuery(goal);
    if (!q.ok()) {
      std::cerr << "ERROR: " << q.status().message() << "\n";
      continue;
    }
    Result<bool> r = q->Next();
    std::cout.flush();
    if (q->halt_code()) return *q->halt_code();
    if (!r.ok()) {
      std::cerr << "ERROR: " << engine::Engine::DescribeError(q->exception()) << "\n";
    } else if (*r) {
      std::cout << q->BindingsText() << ".\n";
    } else {
      std::cout << "false.\n";
    }
  }
  return 0;
}

int RunProlog(const PrologArgs& args) {
  auto engine_or = engine::Engine::Create();
  if (!engine_or.ok()) return Fail(engine_or.status().message());
  engine::Engine& engine = *engine_or.value();
  std::vector<std::string> files = args.consult;
  files.insert(files.end(), args.files.begin(), args.files.end());
  for (const std::string& f : files) {
    std::vector<engine::Diagnostic> diags;
    Status st = engine.ConsultFile(f, &diags);
    PrintDiagnostics(diags);
    if (st.code() == StatusCode::kNotFound) {
      // swipl stops before running any goal and exits 1; the file name is
      // printed as writeq prints the atom.
      std::cerr << "ERROR: Prolog initialisation failed:\nERROR: source_sink `" << QuotedAtom(f)
                << "' does not exist\n";
      return 1;
    }
  }
  int halt = -1;
  for (const std::string& g : args.goals) {
    int rc = RunGoal(engine, g, "-g ", &halt);
    if (halt >= 0) return halt;
    if (rc != 0) return rc;
  }
  if (!args.toplevel.empty()) {
    int rc = RunGoal(engine, args.toplevel, "-t ", &halt);
    if (halt >= 0) return halt;
    return rc == 0 ? 0 : 1;
  }
  return Toplevel(engine);
}

}  // namespace

void RegisterPrologCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<PrologArgs>();
  CLI::App* cmd = app.add_subcommand("prolog", "Run the Prolog engine as `swipl -q` does");
  cmd->add_option("-c,--consult", args->consult, "Consult FILE first (repeatable)");
  cmd->add_option("-g,--goal", args->goals,
                  "Run GOAL after loading (repeatable); stop if it fails");
  cmd->add_option("-t,--toplevel", args->toplevel,
                  "Toplevel goal (e.g. halt) instead of the interactive loop");
  cmd->add_option("files", args->files, "More files to consult");
  cmd->callback([args, &ctx] { ctx.run = [args] { return RunProlog(*args); }; });
}

}  // namespace somkb::cli
