// SPDX-License-Identifier: BSD-3-Clause
//
// A small read helper over a memory TripleStore for the ontology tests: load
// files into named graphs, then ask for objects / subjects of a pattern and the
// transitive rdfs:subClassOf closure, all through the store's index scans.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "somkb/store/rdf_io.h"
#include "somkb/store/triple_store.h"

namespace somkb::ontology_test {

inline constexpr const char* kKr = "http://knowrob.org/kb/knowrob.owl#";
inline constexpr const char* kRdfType = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type";
inline constexpr const char* kSubClassOf = "http://www.w3.org/2000/01/rdf-schema#subClassOf";
inline constexpr const char* kSubPropertyOf = "http://www.w3.org/2000/01/rdf-schema#subPropertyOf";
inline constexpr const char* kDomain = "http://www.w3.org/2000/01/rdf-schema#domain";
inline constexpr const char* kRange = "http://www.w3.org/2000/01/rdf-schema#range";
inline constexpr const char* kLabel = "http://www.w3.org/2000/01/rdf-schema#label";
inline constexpr const char* kComment = "http://www.w3.org/2000/01/rdf-schema#comment";
inline constexpr const char* kOwlClass = "http://www.w3.org/2002/07/owl#Class";
inline constexpr const char* kOwl = "http://www.w3.org/2002/07/owl#";
inline constexpr const char* kXsd = "http://www.w3.org/2001/XMLSchema#";

inline std::string Kr(const std::string& local) { return kKr + local; }

inline std::filesystem::path SourcePath(const std::string& rel) {
  return std::filesystem::path(SOMKB_SOURCE_DIR) / rel;
}
inline std::filesystem::path SharedKnowrob(const std::string& file) {
  return std::filesystem::path(SOMKB_SHARED_DIR) / "data" / "knowrob" / file;
}

// One memory store; graphs named by the caller.
class RdfGraphs {
 public:
  RdfGraphs() : store_(store::TripleStore::OpenMemory()) {}

  // Loads `file` into graph `graph`; returns the report (fails the test on error).
  store::LoadReport Load(const std::filesystem::path& file, const std::string& graph) {
    store::LoadOptions opts;
    opts.graph = graph;
    auto report = store::LoadRdfFile(store_.get(), file, opts);
    EXPECT_TRUE(report.ok()) << report.status();
    snap_ = store_->GetSnapshot();
    return report.ok() ? *report : store::LoadReport{};
  }

  // Loads Turtle text held in memory.
  store::LoadReport LoadText(const std::string& text,
                             const std::string& name,
                             const std::string& graph,
                             store::RdfFormat format = store::RdfFormat::kTurtle) {
    store::WriteBatch batch;
    store::LoadOptions opts;
    opts.graph = graph;
    opts.format = format;
    auto report = store::ParseRdfString(text, name, opts, &batch);
    EXPECT_TRUE(report.ok()) << report.status();
    EXPECT_TRUE(store_->Commit(batch).ok());
    snap_ = store_->GetSnapshot();
    return report.ok() ? *report : store::LoadReport{};
  }

  // IRIs/literals o with (s p o) in graph g ("" = all graphs); values as strings.
  std::vector<store::TermView> Objects(const std::string& s,
                                       const std::string& p,
                                       const std::string& g = "") const {
    std::vector<store::TermView> out;
    store::QuadPattern pat;
    if (!Bind(s, &pat.s) || !Bind(p, &pat.p) || !BindGraph(g, &pat.g)) return out;
    snap_.Scan(pat, [&](const store::Quad& q) {
      out.push_back(snap_.Get(q.o));
      return true;
    });
    return out;
  }

  std::set<std::string> ObjectIris(const std::string& s,
                                   const std::string& p,
                                   const std::string& g = "") const {
    std::set<std::string> out;
    for (const auto& t : Objects(s, p, g)) {
      if (t.is_iri()) out.insert(std::string(t.value));
    }
    return out;
  }

  std::set<std::string> Subjects(const std::string& p,
                                 const std::string& o,
                                 const std::string& g = "") const {
    std::set<std::string> out;
    store::QuadPattern pat;
    if (!Bind(p, &pat.p) || !Bind(o, &pat.o) || !BindGraph(g, &pat.g)) return out;
    snap_.Scan(pat, [&](const store::Quad& q) {
      const auto t = snap_.Get(q.s);
      if (t.is_iri()) out.insert(std::string(t.value));
      return true;
    });
    return out;
  }

  // Number of (?, p, o) matches; o empty = any object.
  uint64_t Count(const std::string& p, const std::string& o = "", const std::string& g = "") const {
    store::QuadPattern pat;
    if (!Bind(p, &pat.p) || (!o.empty() && !Bind(o, &pat.o)) || !BindGraph(g, &pat.g)) return 0;
    return snap_.Count(pat);
  }

  bool Has(const std::string& s,
           const std::string& p,
           const std::string& o,
           const std::string& g = "") const {
    return ObjectIris(s, p, g).count(o) > 0;
  }

  // Named (IRI) ancestors of `cls` by rdfs:subClassOf within graph g.
  std::set<std::string> Ancestors(const std::string& cls, const std::string& g) const {
    std::set<std::string> seen;
    std::vector<std::string> frontier{cls};
    while (!frontier.empty()) {
      const std::string c = frontier.back();
      frontier.pop_back();
      for (const auto& p : ObjectIris(c, kSubClassOf, g)) {
        if (seen.insert(p).second) frontier.push_back(p);
      }
    }
    return seen;
  }

  const store::Snapshot& snapshot() const { return snap_; }

 private:
  bool Bind(const std::string& iri, store::TermId* id) const {
    if (iri.empty()) return true;
    const auto found = snap_.LookupIri(iri);
    if (!found) return false;
    *id = *found;
    return true;
  }
  bool BindGraph(const std::string& g, store::TermId* id) const { return Bind(g, id); }

  std::unique_ptr<store::TripleStore> store_;
  store::Snapshot snap_;
};

}  // namespace somkb::ontology_test
