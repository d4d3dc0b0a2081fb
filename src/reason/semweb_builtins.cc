// SPDX-License-Identifier: BSD-3-Clause
//
// The parts of SWI-Prolog's semweb API that need C++ (the rest is Prolog in
// kb/semweb.pl): rdf_load/1,2 into a graph named by the file's URL, as SWI's
// rdf_load does, loading a file once (and its owl:imports on request);
// rdf_save/1,2; exists_file/1 and getenv/2 (refused, like the file
// predicates, in asks without file access); rdf_register_ns/3 (options accepted);
// '$somkb_rdf_graphs'/1 and '$somkb_rdf_triples'/1 behind rdf_graph/1 and
// rdf_statistics/1; rdf_generation/1; get_time/1.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>

#include "reason/kb_internal.h"
#include "somkb/store/owl_imports.h"
#include "somkb/store/rdf_io.h"
#include "somkb/store/rdf_xml_pieces.h"

namespace somkb::reason::internal {
namespace {

using engine::CallContext;
using engine::TermRef;

std::string FileText(CallContext& ctx, TermRef t) {
  if (t.IsVar()) ctx.ThrowInstantiationError();
  if (t.IsAtom()) return std::string(t.AtomText());
  if (t.IsString()) return t.StringValue();
  ctx.ThrowTypeError("atom", t);
}

// The file an rdf_load/rdf_save argument names: a path or a file:// URL.
std::string FilePath(CallContext& ctx, TermRef t) {
  std::string file = FileText(ctx, t);
  if (file.rfind("file://", 0) == 0) file = file.substr(7);
  return file;
}

// The owl:imports targets stated in `graph`.
std::vector<std::string> GraphImports(const store::Snapshot& snap, const std::string& graph) {
  std::vector<std::string> out;
  auto g = snap.LookupIri(graph);
  auto p = snap.LookupIri("http://www.w3.org/2002/07/owl#imports");
  if (!g || !p) return out;
  snap.Scan(store::QuadPattern{store::kAny, *p, store::kAny, *g}, [&](const store::Quad& q) {
    store::TermView o = snap.Get(q.o);
    if (o.is_iri()) out.emplace_back(o.value);
    return true;
  });
  return out;
}

// Loads `abs` into `graph` unless that graph already holds triples. Returns
// the owl:imports the graph states.
std::vector<std::string> LoadOne(CallContext& ctx,
                                 const std::filesystem::path& abs,
                                 const std::string& graph,
                                 TermRef culprit) {
  QueryState& qs = State(ctx);
  if (auto g = qs.snap.LookupIri(graph);
      g && qs.snap.Count(store::QuadPattern{store::kAny, store::kAny, store::kAny, *g}) > 0)
    return GraphImports(qs.snap, graph);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(abs, ec)) ctx.ThrowExistenceError("source_sink", culprit);
  store::LoadOptions lo;
  lo.graph = graph;
  store::WriteBatch batch;
  auto report = store::ParseRdfFile(abs, lo, &batch);
  if (!report.ok()) {
    TermRef msg = ctx.MakeAtom(report.status().message());
    TermRef args[1] = {msg};
    ctx.ThrowError(ctx.MakeCompound("syntax_error", args));
  }
  Status st = qs.kb->CommitBatch(batch);
  if (!st.ok()) ctx.ThrowResourceError("rdf_store: " + st.message());
  qs.Refresh();
  return GraphImports(qs.snap, graph);
}

// rdf_load(+File, +Options): File a path or file:// URL. graph(G) names the
// graph (default: the file's file:// URL); a graph that already holds
// triples is not loaded again (SWI reloads only a modified file).
// imports(true) also loads the owl:imports, recursively, each into its own
// file:// graph (store::ResolveImport on owl_path(Dirs), then SOMKB_OWL_PATH
// and ROS_PACKAGE_PATH); missing(-List) gives the imports not found (else
// they are named on stderr).
bool RdfLoad(CallContext& ctx, bool with_options) {
  QueryState& qs = State(ctx);
  qs.RefuseFileAccess(ctx, "rdf_load", with_options ? 2 : 1);
  qs.RefuseWrite(ctx, "rdf_load", with_options ? 2 : 1);
  std::string file = FilePath(ctx, ctx.Arg(0));
  std::error_code ec;
  std::filesystem::path abs = std::filesystem::weakly_canonical(file, ec);
  if (ec || !std::filesystem::is_regular_file(abs, ec))
    ctx.ThrowExistenceError("source_sink", ctx.Arg(0));
  std::string graph = "file://" + abs.string();
  bool imports = false;
  store::OwlPath path;
  std::optional<TermRef> missing_out;
  if (with_options) {
    for (TermRef o = ctx.Arg(1); o.IsListCell(); o = o.Arg(1)) {
      TermRef opt = o.Arg(0);
      if (!opt.IsCompound() || opt.Arity() != 1) continue;
      TermRef v = opt.Arg(0);
      if (opt.Name() == "graph" && v.IsAtom()) graph = std::string(v.AtomText());
      if (opt.Name() == "imports" && v.IsAtom()) imports = v.AtomText() == "true";
      if (opt.Name() == "missing") missing_out = v;
      if (opt.Name() == "owl_path") {
        if (v.IsAtom() || v.IsString()) path.Append(FileText(ctx, v));
        for (TermRef d = v; d.IsListCell(); d = d.Arg(1)) path.Append(FileText(ctx, d.Arg(0)));
      }
    }
  }
  std::vector<std::string> imports_named = LoadOne(ctx, abs, graph, ctx.Arg(0));
  std::vector<TermRef> missing;
  if (imports) {
    store::OwlPath env = store::OwlPath::FromEnvironment();
    path.dirs.insert(path.dirs.end(), env.dirs.begin(), env.dirs.end());
    std::vector<std::pair<std::string, std::filesystem::path>> queue;
    for (auto& iri : imports_named) queue.emplace_back(std::move(iri), abs);
    std::set<std::string> seen{abs.string()};
    for (std::size_t i = 0; i < queue.size(); ++i) {
      const auto [iri, from] = queue[i];
      auto found = store::ResolveImport(iri, from, path);
      if (!found) {
        missing.push_back(ctx.MakeAtom(iri));
        if (!missing_out) {
          std::cerr << "Warning: " << from.string() << ": owl:imports <" << iri
                    << "> not found; give its folder in owl_path(Dirs) or SOMKB_OWL_PATH\n";
        }
        continue;
      }
      if (!seen.insert(found->string()).second) continue;
      TermRef name = ctx.MakeAtom(found->string());
      for (auto& next : LoadOne(ctx, *found, "file://" + found->string(), name))
        queue.emplace_back(std::move(next), *found);
    }
  }
  if (missing_out) return ctx.Unify(*missing_out, ctx.MakeList(missing));
  return true;
}

// rdf_save(+File), rdf_save(+File, +Options): writes the triples (all, or
// graph(G)'s) as Turtle for .ttl, N-Triples for .nt, RDF/XML otherwise (SWI's
// rdf_save writes RDF/XML).
bool RdfSave(CallContext& ctx, bool with_options) {
  QueryState& qs = State(ctx);
  qs.RefuseFileAccess(ctx, "rdf_save", with_options ? 2 : 1);
  const std::string file = FilePath(ctx, ctx.Arg(0));
  store::WriteOptions wo;
  wo.format = store::FormatFromPath(file);
  if (wo.format == store::RdfFormat::kAuto) wo.format = store::RdfFormat::kRdfXml;
  if (with_options) {
    for (TermRef o = ctx.Arg(1); o.IsListCell(); o = o.Arg(1)) {
      TermRef opt = o.Arg(0);
      if (opt.IsCompound() && opt.Name() == "graph" && opt.Arity() == 1) {
        auto g = ResourceArg(ctx, opt.Arg(0));
        if (!g) ctx.ThrowInstantiationError();
        auto id = qs.snap.LookupIri(*g);
        if (!id) ctx.ThrowExistenceError("rdf_graph", opt.Arg(0));
        wo.graph = *id;
      }
    }
  }
  std::ofstream out(file, std::ios::binary);
  if (!out) ctx.ThrowPermissionError("open", "source_sink", ctx.Arg(0));
  Status st = store::WriteRdf(qs.snap, wo, &out);
  if (!st.ok()) ctx.ThrowResourceError("rdf_save: " + st.message());
  return true;
}

// exists_file(+File): File names a regular file (SWI's system predicate; a
// file access like rdf_load's).
bool ExistsFile(CallContext& ctx) {
  State(ctx).RefuseFileAccess(ctx, "exists_file", 1);
  std::error_code ec;
  return std::filesystem::is_regular_file(FilePath(ctx, ctx.Arg(0)), ec);
}

// getenv(+Name, -Value): fails when Name is unset. The server's environment
// is its own business: refused where files are.
bool GetEnv(CallContext& ctx) {
  State(ctx).RefuseFileAccess(ctx, "getenv", 2);
  const char* v = std::getenv(FileText(ctx, ctx.Arg(0)).c_str());
  return v != nullptr && ctx.UnifyArg(1, ctx.MakeAtom(v));
}

bool RegisterNs3(CallContext& ctx) {
  TermRef prefix = ctx.Arg(0);
  TermRef ns = ctx.Arg(1);
  if (prefix.IsVar() || ns.IsVar()) ctx.ThrowInstantiationError();
  if (!prefix.IsAtom()) ctx.ThrowTypeError("atom", prefix);
  State(ctx).kb->prefixes().Register(std::string(prefix.AtomText()), FileText(ctx, ns));
  return true;
}

bool Graphs(CallContext& ctx) {
  const store::Snapshot& snap = State(ctx).snap;
  std::set<store::TermId> graphs;
  snap.Scan(store::QuadPattern{}, [&](const store::Quad& q) {
    graphs.insert(q.g);
    return true;
  });
  std::vector<TermRef> items;
  for (store::TermId g : graphs) items.push_back(ctx.MakeAtom(snap.Get(g).value));
  return ctx.UnifyArg(0, ctx.MakeList(items));
}

bool Triples(CallContext& ctx) {
  return ctx.UnifyArg(0, ctx.MakeInt(static_cast<int64_t>(State(ctx).snap.size())));
}

// rdf_generation(-G): changes with every commit (SWI's modification counter).
bool Generation(CallContext& ctx) {
  QueryState& qs = State(ctx);
  qs.Refresh();
  return ctx.UnifyArg(0, ctx.MakeInt(static_cast<int64_t>(qs.snap.version())));
}

bool GetTime(CallContext& ctx) {
  double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return ctx.UnifyArg(0, ctx.MakeFloat(now));
}

// '$somkb_rdf_xml_header'(+XmlBase, -Text) and '$somkb_rdf_xml_subject'(+S,
// ?Graph, -Text): the pieces of rdf_save_header/2 and rdf_save_subject/3
// (kb/semweb.pl writes them to the stream).
bool XmlHeader(CallContext& ctx) {
  std::string base = ctx.Arg(0).IsAtom() ? std::string(ctx.Arg(0).AtomText()) : std::string();
  return ctx.UnifyArg(1, ctx.MakeString(store::RdfXmlHeader(State(ctx).snap, base)));
}

bool XmlSubject(CallContext& ctx) {
  QueryState& qs = State(ctx);
  bool unknown = false;
  auto s = ResourceId(ctx, ctx.Arg(0), &unknown);
  if (!s && !unknown) ctx.ThrowInstantiationError();
  std::optional<store::TermId> g;
  if (!ctx.Arg(1).IsVar()) g = ResourceId(ctx, ctx.Arg(1), &unknown);
  if (unknown) return ctx.UnifyArg(2, ctx.MakeString(""));
  Result<std::string> text = store::RdfXmlSubject(qs.snap, *s, g.value_or(store::kAny));
  if (!text.ok()) {
    TermRef a[2] = {ctx.MakeAtom("rdf_xml_property"), ctx.Arg(0)};
    ctx.ThrowError(ctx.MakeCompound("domain_error", a));
  }
  return ctx.UnifyArg(2, ctx.MakeString(*text));
}

}  // namespace

void QueryState::RefuseFileAccess(CallContext& ctx, const char* name, int arity) const {
  if (file_access) return;
  // error(permission_error(access, source_sink, File), context(Name/Arity, Why)):
  // the message says how a server lets asks touch files.
  TermRef pi[2] = {ctx.MakeAtom(name), ctx.MakeInt(arity)};
  TermRef formal_args[3] = {ctx.MakeAtom("access"), ctx.MakeAtom("source_sink"), ctx.Arg(0)};
  TermRef ctx_args[2] = {
      ctx.MakeCompound("/", pi),
      ctx.MakeAtom("this server does not let asks read or write files; start it with "
                   "'somkb serve --allow-file-access' to allow it")};
  TermRef err[2] = {ctx.MakeCompound("permission_error", formal_args),
                    ctx.MakeCompound("context", ctx_args)};
  ctx.Throw(ctx.MakeCompound("error", err));
}

void RegisterSemwebBuiltins(engine::Engine& e) {
  e.RegisterDet("rdf_load", 1, [](CallContext& c) { return RdfLoad(c, false); });
  e.RegisterDet("rdf_load", 2, [](CallContext& c) { return RdfLoad(c, true); });
  e.RegisterDet("rdf_save", 1, [](CallContext& c) { return RdfSave(c, false); });
  e.RegisterDet("rdf_save", 2, [](CallContext& c) { return RdfSave(c, true); });
  e.RegisterDet("exists_file", 1, ExistsFile);
  e.RegisterDet("getenv", 2, GetEnv);
  e.RegisterDet("rdf_register_ns", 3, RegisterNs3);
  e.RegisterDet("rdf_register_prefix", 3, RegisterNs3);
  e.RegisterDet("$somkb_rdf_graphs", 1, Graphs);
  e.RegisterDet("$somkb_rdf_triples", 1, Triples);
  e.RegisterDet("get_time", 1, GetTime);
  e.RegisterDet("rdf_generation", 1, Generation);
  e.RegisterDet("$somkb_rdf_xml_header", 2, XmlHeader);
  e.RegisterDet("$somkb_rdf_xml_subject", 3, XmlSubject);
}

}  // namespace somkb::reason::internal
