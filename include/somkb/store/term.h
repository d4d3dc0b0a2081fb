// SPDX-License-Identifier: BSD-3-Clause
//
// RDF terms: IRIs, blank nodes and literals (lexical form + datatype IRI +
// language tag), and the integer ids the store's dictionary gives them.
// A Term owns its strings; a TermView points into the store's dictionary and
// stays valid as long as the TripleStore that produced it is alive.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace somkb::store {

// Dense dictionary id of a term; 0 (kAny) is never a real term.
using TermId = std::uint32_t;
inline constexpr TermId kAny = 0;

// Well-known vocabulary IRIs.
namespace vocab {
inline constexpr std::string_view kXsd = "http://www.w3.org/2001/XMLSchema#";
inline constexpr std::string_view kXsdString = "http://www.w3.org/2001/XMLSchema#string";
inline constexpr std::string_view kXsdBoolean = "http://www.w3.org/2001/XMLSchema#boolean";
inline constexpr std::string_view kXsdInteger = "http://www.w3.org/2001/XMLSchema#integer";
inline constexpr std::string_view kXsdInt = "http://www.w3.org/2001/XMLSchema#int";
inline constexpr std::string_view kXsdLong = "http://www.w3.org/2001/XMLSchema#long";
inline constexpr std::string_view kXsdDecimal = "http://www.w3.org/2001/XMLSchema#decimal";
inline constexpr std::string_view kXsdDouble = "http://www.w3.org/2001/XMLSchema#double";
inline constexpr std::string_view kXsdFloat = "http://www.w3.org/2001/XMLSchema#float";
inline constexpr std::string_view kXsdDateTime = "http://www.w3.org/2001/XMLSchema#dateTime";
inline constexpr std::string_view kRdf = "http://www.w3.org/1999/02/22-rdf-syntax-ns#";
inline constexpr std::string_view kRdfType = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type";
inline constexpr std::string_view kRdfLangString =
    "http://www.w3.org/1999/02/22-rdf-syntax-ns#langString";
inline constexpr std::string_view kRdfs = "http://www.w3.org/2000/01/rdf-schema#";
inline constexpr std::string_view kOwl = "http://www.w3.org/2002/07/owl#";
inline constexpr std::string_view kKnowrob = "http://knowrob.org/kb/knowrob.owl#";
}  // namespace vocab

enum class TermKind : std::uint8_t { kIri = 1, kBlank = 2, kLiteral = 3 };

struct TermView;

// An owned RDF term. For literals `datatype` is never empty: a plain literal
// has xsd:string, a language-tagged one rdf:langString (RDF 1.1). The lexical
// form is kept exactly as written ("1.0"^^xsd:float stays "1.0").
//
// `typed_string` marks a literal written "x"^^xsd:string. RDF 1.1 makes it the
// same term as "x", but SWI-Prolog's semweb (and so KnowRob's code) keeps the
// two apart: literal(type(xsd:string, x)) against literal(x). The store keeps
// them as two terms so that both read back as written.
struct Term {
  TermKind kind = TermKind::kIri;
  std::string value;          // IRI, blank-node label (without "_:"), or lexical form
  std::string datatype;       // literals only: datatype IRI
  std::string language;       // literals only: language tag, lower case as given; else empty
  bool typed_string = false;  // literals only: xsd:string written explicitly

  static Term Iri(std::string iri);
  static Term Blank(std::string label);
  // A typed literal; an empty datatype means xsd:string.
  static Term Literal(std::string lexical, std::string datatype = {});
  static Term LangLiteral(std::string lexical, std::string language);
  static Term TypedString(std::string lexical);  // "lexical"^^xsd:string, as written
  static Term Integer(std::int64_t v);           // xsd:integer
  static Term Double(double v);                  // xsd:double, shortest round-trip form
  static Term Boolean(bool v);                   // xsd:boolean

  bool is_iri() const { return kind == TermKind::kIri; }
  bool is_blank() const { return kind == TermKind::kBlank; }
  bool is_literal() const { return kind == TermKind::kLiteral; }

  // N-Triples form: <iri>, _:label, "lex"^^<dt>, "lex"@lang, "lex" (xsd:string;
  // "lex"^^<xsd:string> when typed_string).
  std::string ToNTriples() const;

  friend bool operator==(const Term& a, const Term& b) {
    return a.kind == b.kind && a.value == b.value && a.datatype == b.datatype &&
           a.language == b.language && a.typed_string == b.typed_string;
  }
};

// A non-owning view of a dictionary term (same fields as Term).
struct TermView {
  TermKind kind = TermKind::kIri;
  std::string_view value;
  std::string_view datatype;
  std::string_view language;
  bool typed_string = false;

  TermView() = default;
  TermView(const Term& t)  // NOLINT(google-explicit-constructor): views are cheap
      : kind(t.kind),
        value(t.value),
        datatype(t.datatype),
        language(t.language),
        typed_string(t.typed_string) {}
  TermView(TermKind k, std::string_view v, std::string_view dt = {}, std::string_view lang = {})
      : kind(k), value(v), datatype(dt), language(lang) {}

  bool is_iri() const { return kind == TermKind::kIri; }
  bool is_blank() const { return kind == TermKind::kBlank; }
  bool is_literal() const { return kind == TermKind::kLiteral; }

  Term ToTerm() const;
  std::string ToNTriples() const;
  // The numeric value of an xsd numeric literal (integer, decimal, double, float,
  // int, long, ...) or of an untyped literal that parses as a number; else nullopt.
  std::optional<double> AsDouble() const;

  friend bool operator==(const TermView& a, const TermView& b) {
    return a.kind == b.kind && a.value == b.value && a.datatype == b.datatype &&
           a.language == b.language && a.typed_string == b.typed_string;
  }
};

// The form the store keys a term by: a literal with no datatype gets
// xsd:string (rdf:langString with a language); an IRI or blank node drops any
// datatype or language; typed_string stays only on an xsd:string literal.
TermView Canonical(const TermView& t);

// Hash of a term's content, equal for a Term and a TermView of it.
std::size_t HashTerm(const TermView& t);

// Transparent hash and equality, so maps keyed by Term can be probed with a TermView.
struct TermHash {
  using is_transparent = void;
  std::size_t operator()(const TermView& t) const { return HashTerm(t); }
};
struct TermEqual {
  using is_transparent = void;
  bool operator()(const TermView& a, const TermView& b) const { return a == b; }
};

}  // namespace somkb::store

template <>
struct std::hash<somkb::store::Term> {
  std::size_t operator()(const somkb::store::Term& t) const { return somkb::store::HashTerm(t); }
};
