// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/rdf_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "store/test_util.h"

namespace somkb::store {
namespace {

using testing::TempDir;

std::filesystem::path Write(const TempDir& dir, const std::string& name, const std::string& text) {
  auto p = dir.path() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Triples of a snapshot as strings, blank nodes replaced by a colour from
// iterated neighbourhood refinement (Weisfeiler-Lehman). When every blank node
// gets a distinct colour, equal outputs mean the graphs are isomorphic.
struct CanonicalGraph {
  std::multiset<std::string> triples;
  bool colours_unique = true;
};

CanonicalGraph Canonicalize(const Snapshot& s) {
  std::vector<Quad> quads;
  s.Scan(QuadPattern{}, [&](const Quad& q) {
    quads.push_back(q);
    return true;
  });
  std::map<TermId, std::size_t> colour;
  for (const Quad& q : quads) {
    if (s.Get(q.s).is_blank()) colour[q.s] = 0;
    if (s.Get(q.o).is_blank()) colour[q.o] = 0;
  }
  auto name = [&](TermId id) {
    TermView t = s.Get(id);
    return t.is_blank() ? "_:c" + std::to_string(colour[id]) : t.ToNTriples();
  };
  for (int round = 0; round < 6; ++round) {
    std::map<TermId, std::multiset<std::string>> sig;
    for (const Quad& q : quads) {
      if (colour.count(q.s)) sig[q.s].insert("out " + name(q.p) + " " + name(q.o));
      if (colour.count(q.o)) sig[q.o].insert("in " + name(q.s) + " " + name(q.p));
    }
    std::map<TermId, std::size_t> next;
    for (auto& [id, c] : colour) {
      std::string all = std::to_string(c);
      for (const auto& x : sig[id]) all += "|" + x;
      next[id] = std::hash<std::string>()(all);
    }
    colour = next;
  }
  CanonicalGraph out;
  std::set<std::size_t> seen;
  for (auto& [id, c] : colour) out.colours_unique = out.colours_unique && seen.insert(c).second;
  for (const Quad& q : quads) out.triples.insert(name(q.s) + " " + name(q.p) + " " + name(q.o));
  return out;
}

const char* kKitchenTtl = R"ttl(@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix map: <http://knowrob.org/kb/ias_semantic_map.owl#> .
@prefix unit: <http://qudt.org/vocab/unit#> .
@base <http://knowrob.org/kb/ias_semantic_map.owl> .

map:Cupboard3 a knowrob:Cupboard ;
    knowrob:widthOfObject "0.58"^^xsd:float ;
    knowrob:depthOfObject "0.4"^^xsd:double ;
    knowrob:heightOfObject "0.7" ;
    knowrob:volume "12.5"^^unit:Liter ;
    knowrob:doors 2 ;
    knowrob:open false ;
    knowrob:price 3.50 ;
    knowrob:label "Schrank"@de, "cupboard"@en, "with \"quotes\"\nand a newline" ;
    knowrob:properPhysicalParts map:Door4, <#Handle7> .
map:Door4 knowrob:hingedTo map:Cupboard3 ;
    knowrob:openingTrajectory [ a knowrob:Trajectory ;
        knowrob:pointOnTrajectory [ knowrob:x 0.1 ; knowrob:y 0.2 ] ,
                                  [ knowrob:x 0.3 ; knowrob:y 0.4 ] ] .
map:Perception1 knowrob:startTime "2026-12-13T04:00:00Z"^^xsd:dateTime ;
    knowrob:points ( 1 2 3 ) .
_:lonely knowrob:mentions _:other .
_:other knowrob:name "other" .
)ttl";

TEST(RdfIoTest, TurtleRoundTripIsIsomorphic) {
  TempDir dir;
  auto src = Write(dir, "kitchen.ttl", kKitchenTtl);
  auto a = TripleStore::OpenMemory();
  auto report = LoadRdfFile(a.get(), src);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->format, RdfFormat::kTurtle);
  EXPECT_EQ(report->triples_read, 32u);
  EXPECT_EQ(a->GetSnapshot().size(), 32u);
  EXPECT_EQ(report->prefixes.at("knowrob"), "http://knowrob.org/kb/knowrob.owl#");
  // @base resolves <#Handle7>; types are kept exactly.
  Snapshot sa = a->GetSnapshot();
  EXPECT_TRUE(sa.LookupIri("http://knowrob.org/kb/ias_semantic_map.owl#Handle7"));
  EXPECT_TRUE(sa.Lookup(Term::Literal("12.5", "http://qudt.org/vocab/unit#Liter")));
  EXPECT_TRUE(sa.Lookup(Term::Literal("0.58", std::string(vocab::kXsdFloat))));
  EXPECT_TRUE(sa.Lookup(Term::Literal("3.50", std::string(vocab::kXsdDecimal))));
  EXPECT_TRUE(sa.Lookup(Term::Literal("0.7")));

  for (RdfFormat fmt : {RdfFormat::kTurtle, RdfFormat::kNTriples, RdfFormat::kRdfXml}) {
    std::ostringstream out;
    WriteOptions wo;
    wo.format = fmt;
    // "map:" and "unit:" come from the prefixes the load recorded.
    ASSERT_TRUE(WriteRdf(sa, wo, &out).ok());
    if (fmt == RdfFormat::kTurtle) {
      EXPECT_NE(out.str().find("@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#>"),
                std::string::npos);
      EXPECT_NE(out.str().find("map:Cupboard3"), std::string::npos);
      EXPECT_NE(out.str().find("\"12.5\"^^unit:Liter"), std::string::npos);
    }
    if (fmt == RdfFormat::kRdfXml) {
      EXPECT_NE(out.str().find("xmlns:knowrob=\"http://knowrob.org/kb/knowrob.owl#\""),
                std::string::npos);
      EXPECT_NE(out.str().find("<knowrob:volume rdf:datatype=\"http://qudt.org/vocab/unit#Liter\">"
                               "12.5</knowrob:volume>"),
                std::string::npos);
    }
    auto back = Write(dir,
                      fmt == RdfFormat::kTurtle   ? "back.ttl"
                      : fmt == RdfFormat::kRdfXml ? "back.owl"
                                                  : "back.nt",
                      out.str());
    auto b = TripleStore::OpenMemory();
    auto r2 = LoadRdfFile(b.get(), back);
    ASSERT_TRUE(r2.ok()) << r2.status() << "\n" << out.str();
    CanonicalGraph ca = Canonicalize(sa), cb = Canonicalize(b->GetSnapshot());
    ASSERT_TRUE(ca.colours_unique);
    EXPECT_EQ(ca.triples, cb.triples) << out.str();
  }
}

// SWI-Prolog keeps "x"^^xsd:string apart from "x" (KnowRob's code matches
// literal(type(xsd:string, X))): two terms, each read back and written as given.
TEST(RdfIoTest, ExplicitXsdStringStaysApartFromAPlainLiteral) {
  TempDir dir;
  auto src = Write(dir, "s.ttl",
                   "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
                   "<http://e.org/a> <http://e.org/p> \"Counter\"^^xsd:string , \"Counter\" .\n");
  auto xml = Write(dir, "s.owl",
                   "<?xml version=\"1.0\"?>\n<rdf:RDF "
                   "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\" "
                   "xmlns:e=\"http://e.org/\">\n"
                   "<rdf:Description rdf:about=\"http://e.org/b\">\n"
                   "<e:p rdf:datatype=\"http://www.w3.org/2001/XMLSchema#string\">Island</e:p>\n"
                   "<e:q>Island</e:q>\n"
                   "</rdf:Description>\n</rdf:RDF>\n");
  const auto db = dir.path() / "kb.db";
  {
    auto kb = TripleStore::Open(db);
    ASSERT_TRUE(kb.ok()) << kb.status();
    ASSERT_TRUE(LoadRdfFile(kb->get(), src).ok());
    ASSERT_TRUE(LoadRdfFile(kb->get(), xml).ok());
    Snapshot s = (*kb)->GetSnapshot();
    EXPECT_EQ(s.size(), 4u);
    auto typed = s.Lookup(Term::TypedString("Counter"));
    auto plain = s.Lookup(Term::Literal("Counter"));
    ASSERT_TRUE(typed && plain);
    EXPECT_NE(*typed, *plain);
    EXPECT_TRUE(s.Get(*typed).typed_string);
    EXPECT_FALSE(s.Get(*plain).typed_string);
    EXPECT_TRUE(s.Lookup(Term::TypedString("Island")));
    EXPECT_TRUE(s.Lookup(Term::Literal("Island")));
    EXPECT_EQ(Term::TypedString("Counter").ToNTriples(),
              "\"Counter\"^^<http://www.w3.org/2001/XMLSchema#string>");
    std::ostringstream ttl;
    ASSERT_TRUE(WriteRdf(s, WriteOptions{}, &ttl).ok());
    EXPECT_NE(ttl.str().find("\"Counter\"^^xsd:string"), std::string::npos) << ttl.str();
    auto count = [&](const std::string& needle) {
      std::size_t n = 0;
      for (auto at = ttl.str().find(needle); at != std::string::npos;
           at = ttl.str().find(needle, at + 1))
        ++n;
      return n;
    };
    EXPECT_EQ(count("\"Counter\""), 2u) << ttl.str();  // one typed, one plain
    EXPECT_EQ(count("\"Counter\"^^"), 1u) << ttl.str();
  }
  // The distinction survives a reopen (SQLite keeps it in terms.kind).
  auto kb = TripleStore::Open(db);
  ASSERT_TRUE(kb.ok()) << kb.status();
  Snapshot s = (*kb)->GetSnapshot();
  auto typed = s.Lookup(Term::TypedString("Island"));
  ASSERT_TRUE(typed);
  EXPECT_TRUE(s.Get(*typed).typed_string);
  EXPECT_TRUE(s.Lookup(Term::Literal("Island")));
}

TEST(RdfIoTest, NTriplesReaderHandlesEscapesCommentsAndBlankScopes) {
  TempDir dir;
  auto f =
      Write(dir, "x.nt",
            "# a comment\n"
            "<http://e/s> <http://e/p> \"caf\\u00E9 \\\"x\\\"\\t\" .\r\n"
            "\n"
            "_:b1 <http://e/p> \"1\"^^<http://www.w3.org/2001/XMLSchema#integer> . # trailing\n"
            "<http://e/s> <http://e/p> \"hi\"@en-GB .\n"
            "<http://e/s\\u0041> <http://e/p> _:b1 .");
  auto kb = TripleStore::OpenMemory();
  auto r = LoadRdfFile(kb.get(), f);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 4u);
  Snapshot s = kb->GetSnapshot();
  EXPECT_TRUE(s.Lookup(Term::Literal("caf\xC3\xA9 \"x\"\t")));
  EXPECT_TRUE(s.Lookup(Term::LangLiteral("hi", "en-GB")));
  EXPECT_TRUE(s.LookupIri("http://e/sA"));
  // A second load of the same file gets its own blank node.
  ASSERT_TRUE(LoadRdfFile(kb.get(), f).ok());
  EXPECT_EQ(kb->GetSnapshot().size(), 6u);
}

struct BadInput {
  const char* name;
  std::string text;
  int line;
};

TEST(RdfIoTest, MalformedInputsNameFileAndLineAndLeaveStoreUnchanged) {
  TempDir dir;
  auto kb_or = TripleStore::Open(dir.path() / "kb.db");
  ASSERT_TRUE(kb_or.ok());
  auto& kb = *kb_or;
  ASSERT_TRUE(LoadRdfFile(kb.get(), Write(dir, "good.ttl", kKitchenTtl)).ok());
  const Snapshot before = kb->GetSnapshot();
  std::string ttl = kKitchenTtl;
  std::string binary;
  for (int i = 0; i < 2000; ++i) binary.push_back(static_cast<char>((i * 37) & 0xff));
  const std::vector<BadInput> cases = {
      {"truncated.nt",
       "<http://e/a> <http://e/p> <http://e/b> .\n<http://e/a> <http://e/p> \"unfinished", 2},
      {"truncated2.nt",
       "<http://e/a> <http://e/p> <http://e/b> .\n<http://e/a> <http://e/p> <http://e/", 2},
      {"nodot.nt", "<http://e/a> <http://e/p> <http://e/b>\n", 1},
      {"badiri.nt",
       "<http://e/a> <http://e/p> <http://e/b> .\n<http://e/a b> <http://e/p> <http://e/c> .\n", 2},
      {"relative.nt", "\n\n<a> <http://e/p> <http://e/c> .\n", 3},
      {"badescape.nt", "<http://e/a> <http://e/p> \"x\\q\" .\n", 1},
      {"badlang.nt", "<http://e/a> <http://e/p> \"x\"@ .\n", 1},
      {"baddt.nt", "<http://e/a> <http://e/p> \"x\"^^xsd:int .\n", 1},
      {"litsubject.nt", "\"x\" <http://e/p> <http://e/c> .\n", 1},
      {"truncated.ttl", ttl.substr(0, ttl.find("map:Door4") + 30), 0},
      {"badiri.ttl", "@prefix e: <http://e/> .\n\ne:a e:p <http://e/x y> .\n", 3},
      {"badlit.ttl", "@prefix e: <http://e/> .\ne:a e:p \"never closed .\n", 2},
      {"truncated.owl",
       "<?xml version=\"1.0\"?>\n<rdf:RDF "
       "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">\n"
       "  <rdf:Description rdf:about=\"http://e/a\">\n    <rdf:type "
       "rdf:resource=\"http://e/C\"/>\n",
       0},
      {"binary.ttl", binary, 1},
  };
  for (const auto& c : cases) {
    auto path = Write(dir, c.name, c.text);
    auto r = LoadRdfFile(kb.get(), path);
    ASSERT_FALSE(r.ok()) << c.name;
    const std::string& m = r.status().message();
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.name << ": " << m;
    EXPECT_NE(m.find(path.string() + ":"), std::string::npos) << c.name << ": " << m;
    if (c.line > 0) {
      EXPECT_NE(m.find(path.string() + ":" + std::to_string(c.line) + ":"), std::string::npos)
          << c.name << ": " << m;
    }
    Snapshot after = kb->GetSnapshot();
    EXPECT_EQ(after.size(), before.size()) << c.name;
    EXPECT_EQ(after.version(), before.version()) << c.name;
  }
  // And the durable copy agrees.
  kb.reset();
  auto again = TripleStore::Open(dir.path() / "kb.db");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)->GetSnapshot().size(), before.size());
}

// raptor2's Turtle lexer takes the text's length as an int: a longer text
// aborted the process (longjmp inside the lexer). It is refused before the
// parser instead, naming the limit and what to do; the bound is lowered here
// so that the test needs no 2 GB of text.
TEST(RdfIoTest, TurtleLongerThanTheParserTakesIsRefusedNotAborted) {
  EXPECT_EQ(kMaxTurtleBytes, static_cast<std::size_t>(std::numeric_limits<int>::max()) - 2);
  std::string ttl = "@prefix e: <http://e/> .\n";
  for (int i = 0; i < 200; ++i) ttl += "e:a" + std::to_string(i) + " e:p e:b .\n";
  LoadOptions o;
  o.format = RdfFormat::kTurtle;
  o.max_turtle_bytes = ttl.size() - 1;
  WriteBatch batch;
  auto r = ParseRdfString(ttl, "<told>", o, &batch);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  const std::string& m = r.status().message();
  EXPECT_NE(m.find("<told>: a Turtle text of " + std::to_string(ttl.size()) + " bytes"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("split it"), std::string::npos) << m;
  EXPECT_NE(m.find("N-Triples"), std::string::npos) << m;
  EXPECT_TRUE(batch.empty());
  // At the bound it parses; N-Triples of any length is not Turtle's to refuse.
  o.max_turtle_bytes = ttl.size();
  auto ok = ParseRdfString(ttl, "<told>", o, &batch);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->triples_read, 200u);
  const std::string nt = "<http://e/a> <http://e/p> <http://e/b> .\n";
  LoadOptions n;
  n.format = RdfFormat::kNTriples;
  n.max_turtle_bytes = 1;
  WriteBatch nb;
  ASSERT_TRUE(ParseRdfString(nt, "<told>", n, &nb).ok());
  // A file is refused the same way, and the store is left as it was.
  TempDir dir;
  auto kb = TripleStore::OpenMemory();
  o.max_turtle_bytes = 100;
  auto f = LoadRdfFile(kb.get(), Write(dir, "big.ttl", ttl), o);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("big.ttl: a Turtle text"), std::string::npos)
      << f.status().message();
  EXPECT_EQ(kb->GetSnapshot().size(), 0u);
}

TEST(RdfIoTest, MissingFileIsNotFound) {
  auto kb = TripleStore::OpenMemory();
  auto r = LoadRdfFile(kb.get(), "/nonexistent/dir/x.ttl");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

std::filesystem::path KnowrobDir() {
  return std::filesystem::path(SOMKB_SHARED_DIR) / "data" / "knowrob";
}

// Expected counts are what raptor2's own parser reports: `rapper -c -i rdfxml FILE`
// (statements parsed; the store keeps distinct triples).
TEST(RdfIoTest, KnowrobOntologyLoadsWithRaptorsCount) {
  auto file = KnowrobDir() / "knowrob.owl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "../shared/data/knowrob absent: " << file;
  auto kb = TripleStore::OpenMemory();
  LoadOptions o;
  o.graph = std::string(kTerminologyGraph);
  auto r = LoadRdfFile(kb.get(), file, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 4135u);
  EXPECT_EQ(kb->GetSnapshot().size(), 4135u);
  Snapshot s = kb->GetSnapshot();
  auto g = s.LookupIri(kTerminologyGraph);
  ASSERT_TRUE(g);
  EXPECT_EQ(s.Count(QuadPattern{kAny, kAny, kAny, *g}), 4135u);
  EXPECT_TRUE(s.LookupIri("http://knowrob.org/kb/knowrob.owl#Cupboard"));
}

TEST(RdfIoTest, IasSemanticMapLoadsWithRaptorsCountAndRecordsImports) {
  auto file = KnowrobDir() / "ias_semantic_map.owl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "../shared/data/knowrob absent: " << file;
  auto kb = TripleStore::OpenMemory();
  auto r = LoadRdfFile(kb.get(), file);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 2601u);           // rapper -c
  EXPECT_EQ(kb->GetSnapshot().size(), 2600u);  // one statement is stated twice
  EXPECT_NE(
      std::find(r->imports.begin(), r->imports.end(), "package://knowrob_common/owl/knowrob.owl"),
      r->imports.end());
  bool reported = false;
  for (const auto& s : r->skipped)
    reported |= s.line > 0 && s.reason.find("package://") != std::string::npos;
  EXPECT_TRUE(reported);
  Snapshot s = kb->GetSnapshot();
  auto closet = s.LookupIri("http://knowrob.org/kb/ias_semantic_map.owl#closet0");
  auto width = s.LookupIri("http://knowrob.org/kb/knowrob.owl#widthOfObject");
  ASSERT_TRUE(closet && width);
  std::vector<std::string> widths;
  s.Scan(QuadPattern{*closet, *width, kAny, kAny}, [&](const Quad& q) {
    widths.push_back(s.Get(q.o).ToNTriples());
    return true;
  });
  EXPECT_EQ(widths,
            std::vector<std::string>{"\"1.04643\"^^<http://www.w3.org/2001/XMLSchema#float>"});
}

TEST(RdfIoTest, XmlBaseDifferentFromDefaultNamespaceResolvesAbouts) {
  auto file = KnowrobDir() / "comp_spatial.owl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "../shared/data/knowrob absent: " << file;
  auto kb = TripleStore::OpenMemory();
  auto r = LoadRdfFile(kb.get(), file);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 52u);  // rapper -c
  EXPECT_TRUE(
      kb->GetSnapshot().LookupIri("http://knowrob.org/kb/comp_spatial.owl#computeInCenterOf"));
}

TEST(RdfIoTest, AllKnowrobFixturesLoad) {
  if (!std::filesystem::exists(KnowrobDir())) GTEST_SKIP() << "../shared/data/knowrob absent";
  const std::map<std::string, std::uint64_t> counts = {
      {"comp_spatial.owl", 52},
      {"ias_map_addons.owl", 74},
      {"knowrob_units.owl", 16},
      {"test_comp_spatial.owl", 116}};  // rapper -c
  for (const auto& [name, n] : counts) {
    auto kb = TripleStore::OpenMemory();
    auto r = LoadRdfFile(kb.get(), KnowrobDir() / name);
    ASSERT_TRUE(r.ok()) << name << ": " << r.status();
    EXPECT_EQ(r->triples_read, n) << name;
  }
}

// A lenient RDF/XML load: the quirk fixture has a property element directly
// under rdf:RDF (line 28) that raptor2 rejects; SWI-Prolog reads on.
TEST(RdfIoTest, StrayPropertyElementIsDroppedWithAWarningAndTheRestRead) {
  auto file = KnowrobDir() / "quirks" / "stray_property_element.owl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "../shared/data/knowrob absent: " << file;
  auto kb = TripleStore::OpenMemory();
  auto r = LoadRdfFile(kb.get(), file);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 12u);  // its README: the 12 real triples
  EXPECT_EQ(kb->GetSnapshot().size(), 12u);
  ASSERT_FALSE(r->skipped.empty());
  EXPECT_EQ(r->skipped[0].line, 28);
  EXPECT_NE(r->skipped[0].reason.find("<rdf:type rdf:resource="), std::string::npos)
      << r->skipped[0].reason;
  EXPECT_NE(r->skipped[0].reason.find("forbidden"), std::string::npos) << r->skipped[0].reason;
  Snapshot s = kb->GetSnapshot();
  // Both individuals after the stray element are there.
  auto touch = s.LookupIri("http://knowrob.org/kb/quirk_map.owl#TouchPerception_1");
  auto start = s.LookupIri("http://knowrob.org/kb/knowrob.owl#startTime");
  auto point = s.LookupIri("http://knowrob.org/kb/knowrob.owl#Point3D_1");
  ASSERT_TRUE(touch && start && point);
  EXPECT_EQ(s.Count(QuadPattern{*touch, kAny, kAny, kAny}), 5u);  // 2 types, 3 properties
  EXPECT_EQ(s.Count(QuadPattern{*touch, *start, kAny, kAny}), 1u);
}

// The same quirk put into a real map at several places (generated from the
// published ias_semantic_map.owl): every real statement is read, each stray
// element is reported at its own line.
TEST(RdfIoTest, StrayElementsInARealMapLoseNothingElse) {
  auto file = KnowrobDir() / "ias_semantic_map.owl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "../shared/data/knowrob absent: " << file;
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string stray =
      "\n    <rdf:type rdf:resource=\"http://knowrob.org/kb/knowrob.owl#RotationMatrix3D\"/>\n";
  std::vector<int> lines;
  std::size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    pos = text.find("</owl:NamedIndividual>", pos + text.size() / 4);
    ASSERT_NE(pos, std::string::npos);
    pos += std::string("</owl:NamedIndividual>").size();
    text.insert(pos, stray);
    lines.push_back(static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n')) + 2);
  }
  TempDir dir;
  auto quirky = Write(dir, "ias_semantic_map_quirky.owl", text);
  auto kb = TripleStore::OpenMemory();
  auto r = LoadRdfFile(kb.get(), quirky);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 2601u);  // as the unmodified file (rapper -c)
  EXPECT_EQ(kb->GetSnapshot().size(), 2600u);
  std::vector<int> reported;
  for (const auto& s : r->skipped)
    if (s.reason.rfind("dropped ", 0) == 0) reported.push_back(s.line);
  EXPECT_EQ(reported, lines);
}

TEST(RdfIoTest, LenientRdfXmlStillRejectsWhatIsNotRdfXml) {
  TempDir dir;
  auto kb = TripleStore::OpenMemory();
  // Turtle under an .owl name.
  auto ttl = Write(dir, "a.owl", "@prefix ex: <http://ex.org/> .\nex:a ex:b ex:c .\n");
  auto r = LoadRdfFile(kb.get(), ttl);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("a.owl:"), std::string::npos) << r.status();
  // Mismatched tags: not well-formed XML, so nothing is guessed.
  auto bad = Write(dir, "b.owl",
                   "<?xml version=\"1.0\"?>\n<rdf:RDF "
                   "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">\n"
                   "<rdf:Description rdf:about=\"http://ex.org/a\">\n"
                   "<rdf:type rdf:resource=\"http://ex.org/T\"/>\n"
                   "</rdf:Descriptio>\n</rdf:RDF>\n");
  r = LoadRdfFile(kb.get(), bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("b.owl:"), std::string::npos) << r.status();
  EXPECT_EQ(kb->GetSnapshot().size(), 0u);  // a failed load leaves the store as before
  // A stray element in a small generated file: one commit with the rest.
  auto quirk = Write(dir, "c.owl",
                     "<?xml version=\"1.0\"?>\n<rdf:RDF "
                     "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">\n"
                     "<rdf:Description rdf:about=\"http://ex.org/a\">\n"
                     "<rdf:type rdf:resource=\"http://ex.org/T\"/>\n"
                     "</rdf:Description>\n"
                     "<rdf:type rdf:resource=\"http://ex.org/T\"/>\n"
                     "<rdf:Description rdf:about=\"http://ex.org/b\">\n"
                     "<rdf:type rdf:resource=\"http://ex.org/T\"/>\n"
                     "</rdf:Description>\n</rdf:RDF>\n");
  r = LoadRdfFile(kb.get(), quirk);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->triples_read, 2u);
  ASSERT_EQ(r->skipped.size(), 1u);
  EXPECT_EQ(r->skipped[0].line, 6);
  EXPECT_EQ(kb->GetSnapshot().size(), 2u);
}

// The SOM+ paper's kitchen map with its add-on of 11 recorded opening
// trajectories: SWI-Prolog's rdf_load reads 3,655 triples from the two files
// (2 of them for the add-on's stray element, which this reader drops).
TEST(RdfIoTest, SomPlusMapWithTrajectoryAddOnLoads) {
  const char* dir = std::getenv("SOMKB_SOMPLUS_MAP_DIR");
  if (dir == nullptr)
    GTEST_SKIP() << "the SOM+ map and its trajectory add-on are not in ../shared/data/knowrob; "
                    "set SOMKB_SOMPLUS_MAP_DIR to a folder holding them (*.owl) to run this";
  auto kb = TripleStore::OpenMemory();
  std::uint64_t read = 0;
  bool dropped = false;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".owl") continue;
    auto r = LoadRdfFile(kb.get(), e.path());
    ASSERT_TRUE(r.ok()) << r.status();
    read += r->triples_read;
    for (const auto& s : r->skipped) dropped |= s.reason.rfind("dropped ", 0) == 0;
  }
  EXPECT_TRUE(dropped);
  EXPECT_EQ(read, 3655u - 2u);
}

}  // namespace
}  // namespace somkb::store
