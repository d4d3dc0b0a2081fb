// SPDX-License-Identifier: BSD-3-Clause
//
// The parts of SWI-Prolog's semweb API that need C++ (the rest is Prolog in
// kb/semweb.pl): rdf_load/1,2 into a graph named by the file's URL, as SWI's
// rdf_load does, loading a file once; rdf_register_ns/3 (options accepted);
// '$somkb_rdf_graphs'/1 and '$somkb_rdf_triples'/1 behind rdf_graph/1 and
// rdf_statistics/1; rdf_generation/1; get_time/1.
#include <chrono>
#include <filesystem>
#include <set>

#include "reason/kb_internal.h"
#include "somkb/store/rdf_io.h"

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

// rdf_load(+File, +Options): File a path or file:// URL. graph(G) names the
// graph (default: the file's file:// URL); a graph that already holds
// triples is not loaded again (SWI reloads only a modified file).
bool RdfLoad(CallContext& ctx, bool with_options) {
  std::string file = FileText(ctx, ctx.Arg(0));
  if (file.rfind("file://", 0) == 0) file = file.substr(7);
  std::error_code ec;
  std::filesystem::path abs = std::filesystem::weakly_canonical(file, ec);
  if (ec || !std::filesystem::is_regular_file(abs, ec))
    ctx.ThrowExistenceError("source_sink", ctx.Arg(0));
  store::LoadOptions lo;
  lo.graph = "file://" + abs.string();
  if (with_options) {
    for (TermRef o = ctx.Arg(1); o.IsListCell(); o = o.Arg(1)) {
      TermRef opt = o.Arg(0);
      if (opt.IsCompound() && opt.Name() == "graph" && opt.Arity() == 1 && opt.Arg(0).IsAtom())
        lo.graph = std::string(opt.Arg(0).AtomText());
    }
  }
  QueryState& qs = State(ctx);
  if (auto g = qs.snap.LookupIri(lo.graph);
      g && qs.snap.Count(store::QuadPattern{store::kAny, store::kAny, store::kAny, *g}) > 0)
    return true;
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
  return true;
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

}  // namespace

void RegisterSemwebBuiltins(engine::Engine& e) {
  e.RegisterDet("rdf_load", 1, [](CallContext& c) { return RdfLoad(c, false); });
  e.RegisterDet("rdf_load", 2, [](CallContext& c) { return RdfLoad(c, true); });
  e.RegisterDet("rdf_register_ns", 3, RegisterNs3);
  e.RegisterDet("rdf_register_prefix", 3, RegisterNs3);
  e.RegisterDet("$somkb_rdf_graphs", 1, Graphs);
  e.RegisterDet("$somkb_rdf_triples", 1, Triples);
  e.RegisterDet("get_time", 1, GetTime);
  e.RegisterDet("rdf_generation", 1, Generation);
}

}  // namespace somkb::reason::internal
