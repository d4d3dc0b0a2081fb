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
#include "somkb/store/owl_imports.h"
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
//
// With follow_imports, each RDF file's owl:imports are resolved on `owl_path`
// (store::ResolveImport) and loaded after it, each file once; an import not
// found is named on stderr and the rest still loads.
int RunLoadThroughKb(const CliContext& ctx,
                     const std::vector<std::string>& files_in,
                     const std::string& graph,
                     bool follow_imports,
                     const store::OwlPath& owl_path) {
  auto kb = reason::KnowledgeBase::Open(ctx.kb_path);
  if (!kb.ok() && kb.status().code() == StatusCode::kInvalidArgument && files_in.size() == 1) {
    // A stored rule source does not load (written by an older somkb): let a
    // fixed file of that name replace it, checked for syntax only.
    return RepairRuleSource(ctx, files_in[0], kb.status().message());
  }
  if (!kb.ok()) return Fail(ctx.kb_path + ": " + kb.status().message());
  std::vector<std::string> files = files_in;
  std::vector<std::string> loaded;  // canonical paths, so that each file loads once
  auto canonical = [](const std::string& f) {
    std::error_code ec;
    auto c = std::filesystem::weakly_canonical(f, ec);
    return ec ? f : c.string();
  };
  int missing = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string file = files[i];
    if (std::find(loaded.begin(), loaded.end(), canonical(file)) != loaded.end()) continue;
    loaded.push_back(canonical(file));
    auto summary = (*kb)->Load(file, IsRuleFile(file) ? std::string() : graph);
    if (!summary.ok())
      return Fail(summary.status().message() + " (nothing of " + file + " was stored)");
    if (follow_imports && summary->kind == "rdf") {
      auto& skipped = summary->rdf.skipped;  // "recorded, not fetched": fetched here
      skipped.erase(std::remove_if(skipped.begin(), skipped.end(),
                                   [](const store::SkippedItem& s) {
                                     return s.reason.rfind("owl:imports <", 0) == 0;
                                   }),
                    skipped.end());
      for (const std::string& iri : summary->rdf.imports) {
        auto found = store::ResolveImport(iri, file, owl_path);
        if (found) {
          files.push_back(found->string());
        } else {
          ++missing;
          std::cerr << file << ": owl:imports <" << iri
                    << "> not found; add the folder holding it with --owl-path DIR (or "
                       "SOMKB_OWL_PATH)\n";
        }
      }
    }
    if (ctx.quiet) continue;
    if (summary->kind == "rules") {
      fmt::print("{}: rules stored as '{}', consulted by every query on this KB\n", file,
                 std::filesystem::path(file).filename().string());
    } else {
      PrintRdfReport(file, summary->rdf,
                     graph.empty() ? std::string(store::kAssertionGraph) : graph);
    }
  }
  if (missing > 0 && !ctx.quiet) fmt::print("{} owl:imports not found (named above)\n", missing);
  return 0;
}

int RunLoad(const CliContext& ctx,
            const std::vector<std::string>& files,
            const std::string& graph_arg,
            bool follow_imports,
            const std::vector<std::string>& owl_dirs) {
  const std::string graph = GraphIri(graph_arg);
  if (ctx.kb_path.empty()) {
    return Fail("no knowledge base given; pass --kb FILE.db before the command");
  }
  store::OwlPath path;
  for (const std::string& d : owl_dirs) path.Append(d);
  store::OwlPath env = store::OwlPath::FromEnvironment();
  path.dirs.insert(path.dirs.end(), env.dirs.begin(), env.dirs.end());
  return RunLoadThroughKb(ctx, files, graph, follow_imports, path);
}

int RunExport(const CliContext& ctx,
              const std::string& format_name,
              const std::string& out_path,
              const std::string& graph) {
  auto format = store::ParseFormatName(format_name);
  if (!format || *format == store::RdfFormat::kAuto) {
    return Fail("unknown export format '" + format_name +
                "'; use --format turtle, ntriples or rdfxml");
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
    bool follow_imports = false;
    std::vector<std::string> owl_dirs;
  };
  auto args = std::make_shared<Args>();

  CLI::App* load =
      app.add_subcommand("load", "Load RDF files (N-Triples, Turtle, RDF/XML) or .pl rule files");
  load->add_option("files", args->files, "Files to load, each as one transaction")->required();
  load->add_option("--graph", args->graph,
                   "Graph IRI to load into, or T / A / S (default A: assertions)");
  load->add_flag("--follow-imports", args->follow_imports,
                 "Also load the owl:imports of each RDF file (package://PKG/path, relative "
                 "and file:// IRIs, ontology IRIs by file name), each file once");
  load->add_option("--owl-path", args->owl_dirs,
                   "Folder (or DIR:DIR...) searched for imports: packages as DIR/PKG, or a "
                   "package itself; then SOMKB_OWL_PATH and ROS_PACKAGE_PATH");
  load->callback([&ctx, args] {
    ctx.run = [&ctx, args] {
      return RunLoad(ctx, args->files, args->graph, args->follow_imports, args->owl_dirs);
    };
  });

  CLI::App* exp =
      app.add_subcommand("export", "Write the knowledge base as Turtle, N-Triples or RDF/XML");
  exp->add_option("--format", args->format, "turtle (default), ntriples or rdfxml");
  exp->add_option("--graph", args->export_graph, "Only this graph (IRI, or T / A / S)");
  exp->add_option("out", args->out, "Output file (default: standard output)");
  exp->callback([&ctx, args] {
    ctx.run = [&ctx, args] { return RunExport(ctx, args->format, args->out, args->export_graph); };
  });

  CLI::App* stats = app.add_subcommand("stats", "Triples per graph, distinct terms, db size");
  stats->callback([&ctx] { ctx.run = [&ctx] { return RunStats(ctx); }; });
}

}  // namespace somkb::cli
