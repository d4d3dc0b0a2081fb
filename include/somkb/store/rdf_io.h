// SPDX-License-Identifier: BSD-3-Clause
//
// Reading RDF (N-Triples, Turtle, RDF/XML) into a store and writing it back
// (Turtle with prefixes, N-Triples, RDF/XML). Loading is lenient where SWI-Prolog's
// semweb is (KnowRob OWL files load as published) and reports what it skipped;
// a file with a syntax error is rejected as a whole, naming file, line and
// reason, and the store is left exactly as before (a load is one commit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/store/snapshot.h"
#include "somkb/store/triple_store.h"
#include "somkb/store/write_batch.h"

namespace somkb::store {

enum class RdfFormat { kAuto, kNTriples, kTurtle, kRdfXml };

// Guesses the format from the extension (.nt, .ttl, .owl/.rdf/.xml); kAuto if unknown.
RdfFormat FormatFromPath(const std::filesystem::path& path);
// "ntriples", "turtle", "rdfxml"; and parsing of the same names (nullopt if unknown).
std::string_view FormatName(RdfFormat format);
std::optional<RdfFormat> ParseFormatName(std::string_view name);

// The longest Turtle text raptor2 can parse at once: its Turtle parser
// buffers the whole text and hands the lexer its length as an int, which
// flex grows by 2; past this the length wraps and the process aborts inside
// the lexer. N-Triples and RDF/XML are read in pieces and have no such limit.
inline constexpr std::size_t kMaxTurtleBytes = 2'147'483'645;  // INT_MAX - 2

struct LoadOptions {
  std::string graph = std::string(kAssertionGraph);  // graph IRI the triples go to
  RdfFormat format = RdfFormat::kAuto;               // kAuto: from extension, then content
  std::string base_iri;                              // empty: file:// URI of the file
  // A Turtle text longer than this is refused (InvalidArgument, asking to
  // split it) before it reaches the parser; lower it to test the refusal.
  std::size_t max_turtle_bytes = kMaxTurtleBytes;
};

// Something the loader passed over instead of failing.
struct SkippedItem {
  int line = 0;        // 1-based; 0 when unknown
  std::string reason;  // e.g. "owl:imports of package://... recorded, not fetched"
};

struct LoadReport {
  std::uint64_t triples_read = 0;               // statements parsed
  std::uint64_t triples_added = 0;              // quads new to the store (after Commit)
  std::vector<std::string> imports;             // owl:imports targets (recorded, not fetched)
  std::map<std::string, std::string> prefixes;  // prefix -> namespace seen in the file
  std::vector<SkippedItem> skipped;
  RdfFormat format = RdfFormat::kAuto;  // the format actually parsed
};

// Parses `file` into `batch` (nothing is committed). On a syntax error
// returns InvalidArgument "FILE:LINE: reason; fix ... and load again".
Result<LoadReport> ParseRdfFile(const std::filesystem::path& file,
                                const LoadOptions& options,
                                WriteBatch* batch);
// Parses text held in memory; `source_name` names it in errors.
Result<LoadReport> ParseRdfString(std::string_view text,
                                  std::string_view source_name,
                                  const LoadOptions& options,
                                  WriteBatch* batch);
// Parses `file` and commits it as one transaction. The file's namespace
// prefixes are recorded as metadata "prefix.NAME" (WriteRdf offers them).
Result<LoadReport> LoadRdfFile(TripleStore* store,
                               const std::filesystem::path& file,
                               const LoadOptions& options = {});

struct WriteOptions {
  RdfFormat format = RdfFormat::kTurtle;  // kTurtle, kNTriples or kRdfXml
  TermId graph = kAny;                    // kAny: every graph, merged
  // Extra prefixes for Turtle (rdf, rdfs, owl, xsd, knowrob are always offered,
  // and so are those recorded by loads; these override both).
  std::map<std::string, std::string> prefixes;
};

// Writes the quads of `snapshot` (one graph or all) as triples.
Status WriteRdf(const Snapshot& snapshot, const WriteOptions& options, std::ostream* out);

}  // namespace somkb::store
