// SPDX-License-Identifier: BSD-3-Clause
//
// somkb load / export / stats: the store's command-line face. `load` opens the
// KB as every other command does (KnowledgeBase::Open: T-box on creation,
// rules) and loads through it; export and stats only read the store.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/store/rdf_io.h"
#include "somkb/store/triple_store.h"

namespace somkb::cli {
namespace {

using store::TripleStore;

Result<std::unique_ptr<TripleStore>> OpenKb(const CliContext& ctx, bool read_only = false) {
  if (ctx.kb_path.empty()) {
    return InvalidArgumentError("no knowledge base given; pass --kb FILE.db before the command");
  }
  std::error_code ec;
  if (read_only && !std::filesystem::exists(ctx.kb_path, ec)) {
    return NotFoundError(ctx.kb_path + ": no such knowledge base; create it with 'somkb --kb " +
                         ctx.kb_path + " load FILE...'");
  }
  store::StoreOptions options;
  options.read_only = read_only;
  return TripleStore::Open(ctx.kb_path, options);
}

bool IsRuleFile(const std::string& file) {
  return file.size() > 3 && file.compare(file.size() - 3, 3, ".pl") == 0;
}

std::string GraphIri(const std::string& graph) {
  if (graph == "T") return std::string(store::kTerminologyGraph);
  if (graph == "A") return std::string(store::kAssertionGraph);
  if (graph == "S") return std::string(store::kSpatialGraph);
  return graph;
}

void PrintRdfReport(const std::string& file,
                    const store::LoadReport& report,
                    const std::string& graph) {
  fmt::print("{}: {} triples read, {} new, into <{}> ({})\n", file, report.triples_read,
             report.triples_added, graph, store::FormatName(report.format));
  for (const auto& s : report.skipped) fmt::print("  {}:{}: {}\n", file, s.line, s.reason);
}

int RepairRuleSource(const CliContext& ctx, const std::string& file, const std::string& why) {
  const std::string name = std::filesystem::path(file).filename().string();
  if (!IsRuleFile(file) || why.find("'" + name + "'") == std::string::npos) {
    return Fail(ctx.kb_path + ": " + why);
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) return Fail(file + ": cannot read the file; check the path");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Status st = reason::CheckRuleSyntax(text, file);
  if (!st.ok()) return Fail(st.message() + " (nothing of " + file + " was stored)");
  auto store = OpenKb(ctx);
  if (!store.ok()) return Fail(store.status().message());
  store::WriteBatch batch;
  batch.PutRuleSource(name, std::move(text));
  st = (*store)->Commit(batch);
  if (!st.ok()) return Fail(st.message());
  if (!ctx.quiet)
    fmt::print("{}: replaced the stored rule source '{}' that did not load\n", file, name);
  return 0;
}

// The whole load goes through the KnowledgeBase, so a KB created by `load`
// is the one `query` or `import` would create (T graph included). A rule
// file's syntax is checked, it is consulted (so a failing directive is caught
// now, not at the next open) and only then persisted under its file name, so
// that every later query on this KB sees the rules.
int RunLoadThroughKb(const CliContext& ctx,
                     const std::vector<std::string>& files,
                     const std::string& graph) {
  auto kb = reason::KnowledgeBase::Open(ctx.kb_path);
  if (!kb.ok() && kb.status().code() == StatusCode::kInvalidArgument && files.size() == 1) {
    // A stored rule source does not load (written by an older somkb): let a
    // fixed file of that name replace it, checked for syntax only.
    return RepairRuleSource(ctx, files[0], kb.status().message());
  }
  if (!kb.ok()) return Fail(ctx.kb_path + ": " + kb.status().message());
  for (const std::string& file : files) {
    auto summary = (*kb)->Load(file, IsRuleFile(file) ? std::string() : graph);
    if (!summary.ok())
      return Fail(summary.status().message() + " (nothing of " + file + " was stored)");
    if (ctx.quiet) continue;
    if (summary->kind == "rules") {
      fmt::print("{}: rules stored as '{}', consulted by every query on this KB\n", file,
                 std::filesystem::path(file).filename().string());
    } else {
      PrintRdfReport(file, summary->rdf,
                     graph.empty() ? std::string(store::kAssertionGraph) : graph);
    }
  }
  return 0;
}

int RunLoad(const CliContext& ctx,
            const std::vector<std::string>& files,
            const std::string& graph_arg) {
  const std::string graph = GraphIri(graph_arg);
  if (ctx.kb_path.empty()) {
    return Fail("no knowledge base given; pass --kb FILE.db before the command");
  }
  return RunLoadThroughKb(ctx, files, graph);
}

int RunExport(const CliContext& ctx,
              const std::string& format_name,
              const std::string& out_path,
              const std::string& graph) {
  auto format = store::ParseFormatName(format_name);
  if (!format || (*format != store::RdfFormat::kTurtle && *format != store::RdfFormat::kNTriples)) {
    return Fail("unknown export format '" + format_name + "'; use --format turtle or ntriples");
  }
  auto kb = OpenKb(ctx, /*read_only=*/true);
  if (!kb.ok()) return Fail(kb.status().message());
  store::Snapshot snap = (*kb)->GetSnapshot();
  store::WriteOptions options;
  options.format = *format;
  if (!graph.empty()) {
    const std::string iri = GraphIri(graph);
    auto id = snap.LookupIri(iri);
    if (!id)
      return Fail("the knowledge base has no graph <" + iri + ">; run 'somkb stats' to list them");
    options.graph = *id;
  }
  Status st;
  if (out_path.empty() || out_path == "-") {
    st = store::WriteRdf(snap, options, &std::cout);
  } else {
    std::ofstream out(out_path, std::ios::binary);
    if (!out)
      return Fail(out_path + ": cannot create the file; check the directory and permissions");
    st = store::WriteRdf(snap, options, &out);
  }
  if (!st.ok()) return Fail(st.message());
  return 0;
}

int RunStats(const CliContext& ctx) {
  auto kb = OpenKb(ctx, /*read_only=*/true);
  if (!kb.ok()) return Fail(kb.status().message());
  store::StoreStats s = (*kb)->Stats();
  fmt::print("knowledge base: {}\n", ctx.kb_path);
  fmt::print("triples:        {}\n", s.quads);
  for (const auto& [g, n] : s.per_graph) fmt::print("  <{}>: {}\n", g, n);
  fmt::print("distinct terms: {}\n", s.terms);
  fmt::print("rule sources:   {}\n", s.rule_sources);
  fmt::print("db size:        {} bytes\n", s.file_bytes);
  fmt::print("memory:         {} bytes\n", s.memory_bytes);
  return 0;
}

}  // namespace

void RegisterStoreCommands(CLI::App& app, CliContext& ctx) {
  struct Args {
    std::vector<std::string> files;
    std::string graph;
    std::string format = "turtle";
    std::string out;
    std::string export_graph;
  };
  auto args = std::make_shared<Args>();

  CLI::App* load =
      app.add_subcommand("load", "Load RDF files (N-Triples, Turtle, RDF/XML) or .pl rule files");
  load->add_option("files", args->files, "Files to load, each as one transaction")->required();
  load->add_option("--graph", args->graph,
                   "Graph IRI to load into, or T / A / S (default A: assertions)");
  load->callback(
      [&ctx, args] { ctx.run = [&ctx, args] { return RunLoad(ctx, args->files, args->graph); }; });

  CLI::App* exp = app.add_subcommand("export", "Write the knowledge base as Turtle or N-Triples");
  exp->add_option("--format", args->format, "turtle (default) or ntriples");
  exp->add_option("--graph", args->export_graph, "Only this graph (IRI, or T / A / S)");
  exp->add_option("out", args->out, "Output file (default: standard output)");
  exp->callback([&ctx, args] {
    ctx.run = [&ctx, args] { return RunExport(ctx, args->format, args->out, args->export_graph); };
  });

  CLI::App* stats = app.add_subcommand("stats", "Triples per graph, distinct terms, db size");
  stats->callback([&ctx] { ctx.run = [&ctx] { return RunStats(ctx); }; });
}

}  // namespace somkb::cli
