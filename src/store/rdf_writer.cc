// SPDX-License-Identifier: BSD-3-Clause
//
// Turtle, N-Triples and RDF/XML writers. Blank nodes are written as _:b<id>
// (rdf:nodeID="b<id>" in RDF/XML: their dictionary id), so labels are always
// valid and stable within one export.
#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "somkb/store/rdf_io.h"
#include "somkb/store/rdf_xml_pieces.h"
#include "store/index.h"

namespace somkb::store {
namespace {

struct Prefix {
  std::string name;
  std::string ns;
};

bool IsLocalName(std::string_view s) {
  if (s.empty()) return false;
  auto ok = [](char c, bool first) {
    bool letter = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    if (first) return letter;
    return letter || (c >= '0' && c <= '9') || c == '-';
  };
  if (!ok(s[0], true)) return false;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (!ok(s[i], false)) return false;
  return true;
}

// XML text or attribute value: the five specials and the control characters
// XML 1.0 cannot hold (dropped: they have no representation).
void AppendXml(std::string_view s, std::string* out) {
  for (char c : s) {
    switch (c) {
      case '&':
        out->append("&amp;");
        break;
      case '<':
        out->append("&lt;");
        break;
      case '>':
        out->append("&gt;");
        break;
      case '"':
        out->append("&quot;");
        break;
      case '\n':
        out->append("&#10;");
        break;
      case '\r':
        out->append("&#13;");
        break;
      case '\t':
        out->append("&#9;");
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20) out->push_back(c);
    }
  }
}

// An RDF/XML property element needs the predicate as namespace + NCName:
// the split is after the last '#' or '/' with an NCName after it.
bool SplitForXml(std::string_view iri, std::string_view* ns, std::string_view* local) {
  std::size_t cut = iri.find_last_of("#/");
  if (cut == std::string_view::npos) return false;
  *ns = iri.substr(0, cut + 1);
  *local = iri.substr(cut + 1);
  if (local->empty()) return false;
  auto letter = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
           static_cast<unsigned char>(c) >= 0x80;
  };
  if (!letter((*local)[0])) return false;
  for (char c : *local)
    if (!letter(c) && !(c >= '0' && c <= '9') && c != '-' && c != '.') return false;
  return true;
}

class Writer {
 public:
  Writer(const Snapshot& snap, const WriteOptions& options, std::ostream* out)
      : snap_(snap), options_(options), out_(out) {
    if (options.format == RdfFormat::kTurtle) {
      std::map<std::string, std::string> all = {{"rdf", std::string(vocab::kRdf)},
                                                {"rdfs", std::string(vocab::kRdfs)},
                                                {"owl", std::string(vocab::kOwl)},
                                                {"xsd", std::string(vocab::kXsd)},
                                                {"knowrob", std::string(vocab::kKnowrob)}};
      for (const auto& [k, v] : snap.MetaWithPrefix("prefix.")) {
        std::string name = k.substr(7);
        if ((name.empty() || IsLocalName(name)) && !v.empty()) all[name] = v;
      }
      for (const auto& [k, v] : options.prefixes) all[k] = v;
      for (const auto& [k, v] : all) prefixes_.push_back({k, v});
      // Longest namespace first, so the most specific prefix wins.
      std::sort(prefixes_.begin(), prefixes_.end(),
                [](const Prefix& a, const Prefix& b) { return a.ns.size() > b.ns.size(); });
    }
  }

  void Iri(std::string_view iri, std::string* out) const {
    if (options_.format == RdfFormat::kTurtle) {
      for (const auto& p : prefixes_) {
        if (iri.size() > p.ns.size() && iri.compare(0, p.ns.size(), p.ns) == 0 &&
            IsLocalName(iri.substr(p.ns.size()))) {
          out->append(p.name).push_back(':');
          out->append(iri.substr(p.ns.size()));
          return;
        }
      }
    }
    out->append(TermView(TermKind::kIri, iri).ToNTriples());
  }

  void Node(TermId id, std::string* out) const {
    TermView t = snap_.Get(id);
    switch (t.kind) {
      case TermKind::kIri:
        Iri(t.value, out);
        break;
      case TermKind::kBlank:
        out->append("_:b").append(std::to_string(id));
        break;
      case TermKind::kLiteral: {
        TermView plain(TermKind::kLiteral, t.value, vocab::kXsdString, t.language);
        out->append(plain.ToNTriples());
        if (t.language.empty() && (t.datatype != vocab::kXsdString || t.typed_string)) {
          out->append("^^");
          Iri(t.datatype, out);
        }
        break;
      }
    }
  }

  Status Run() {
    std::vector<internal::Key> triples;
    QuadPattern all;
    all.g = options_.graph;
    snap_.Scan(all, [&](const Quad& q) {
      triples.push_back(internal::Key{q.s, q.p, q.o});
      return true;
    });
    if (options_.graph == kAny) {  // the same triple in two graphs is written once
      std::sort(triples.begin(), triples.end());
      triples.erase(std::unique(triples.begin(), triples.end()), triples.end());
    }
    std::string buf;
    buf.reserve(1 << 20);
    auto flush = [&]() {
      out_->write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    };
    if (options_.format == RdfFormat::kRdfXml) {
      SOMKB_RETURN_IF_ERROR(RdfXml(triples, &buf, flush));
    } else if (options_.format == RdfFormat::kNTriples) {
      for (const auto& t : triples) {
        Node(t.a, &buf);
        buf.push_back(' ');
        Node(t.b, &buf);
        buf.push_back(' ');
        Node(t.c, &buf);
        buf.append(" .\n");
        if (buf.size() > (1 << 20)) flush();
      }
    } else {
      std::vector<Prefix> by_name = prefixes_;
      std::sort(by_name.begin(), by_name.end(),
                [](const Prefix& a, const Prefix& b) { return a.name < b.name; });
      for (const auto& p : by_name) buf.append("@prefix " + p.name + ": <" + p.ns + "> .\n");
      buf.push_back('\n');
      for (std::size_t i = 0; i < triples.size();) {
        TermId s = triples[i].a;
        Node(s, &buf);
        bool first_pred = true;
        while (i < triples.size() && triples[i].a == s) {
          TermId p = triples[i].b;
          buf.append(first_pred ? "\n    " : " ;\n    ");
          first_pred = false;
          TermView pv = snap_.Get(p);
          if (pv.value == vocab::kRdfType)
            buf.push_back('a');
          else
            Node(p, &buf);
          bool first_obj = true;
          while (i < triples.size() && triples[i].a == s && triples[i].b == p) {
            buf.append(first_obj ? " " : ", ");
            first_obj = false;
            Node(triples[i].c, &buf);
            ++i;
          }
        }
        buf.append(" .\n\n");
        if (buf.size() > (1 << 20)) flush();
      }
    }
    flush();
    out_->flush();
    if (!*out_)
      return IOError("writing the RDF output failed (disk full or closed pipe?); check the output");
    return Status::Ok();
  }

 private:
  template <typename Flush>
  Status RdfXml(const std::vector<internal::Key>& triples, std::string* buf, Flush& flush) {
    // Namespaces of the predicates, known prefixes first, others ns1, ns2, ...
    std::map<std::string, std::string, std::less<>> ns_prefix;
    std::map<std::string, std::string> known = {{std::string(vocab::kRdf), "rdf"},
                                                {std::string(vocab::kRdfs), "rdfs"},
                                                {std::string(vocab::kOwl), "owl"},
                                                {std::string(vocab::kXsd), "xsd"},
                                                {std::string(vocab::kKnowrob), "knowrob"}};
    std::set<std::string> used_names = {"rdf", "rdfs", "owl", "xsd", "knowrob", "xml"};
    for (const auto& [k, v] : snap_.MetaWithPrefix("prefix.")) {
      std::string name = k.substr(7);
      if (IsLocalName(name) && !v.empty() && !known.count(v) && !used_names.count(name) &&
          name.find('.') == std::string::npos) {
        known[v] = name;
        used_names.insert(name);
      }
    }
    ns_prefix[std::string(vocab::kRdf)] = "rdf";
    int next = 1;
    for (const auto& t : triples) {
      std::string_view ns, local;
      TermView p = snap_.Get(t.b);
      if (!SplitForXml(p.value, &ns, &local)) {
        return InvalidArgumentError("RDF/XML cannot write the property <" + std::string(p.value) +
                                    "> (its IRI does not end in an XML name); save as Turtle "
                                    "(.ttl) instead");
      }
      if (ns_prefix.find(ns) != ns_prefix.end()) continue;
      auto k = known.find(std::string(ns));
      if (k != known.end()) {
        ns_prefix[std::string(ns)] = k->second;
      } else {
        std::string name;
        do name = "ns" + std::to_string(next++);
        while (used_names.count(name));
        used_names.insert(name);
        ns_prefix[std::string(ns)] = name;
      }
    }
    buf->append("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<rdf:RDF");
    for (const auto& [ns, name] : ns_prefix) {
      buf->append("\n    xmlns:" + name + "=\"");
      AppendXml(ns, buf);
      buf->push_back('"');
    }
    buf->append(">\n");
    auto node_attr = [&](TermId id, const char* about) {
      TermView v = snap_.Get(id);
      if (v.is_blank()) {
        buf->append(" rdf:nodeID=\"b").append(std::to_string(id)).append("\"");
      } else {
        buf->append(" ").append(about).append("=\"");
        AppendXml(v.value, buf);
        buf->push_back('"');
      }
    };
    for (std::size_t i = 0; i < triples.size();) {
      TermId s = triples[i].a;
      buf->append("\n  <rdf:Description");
      node_attr(s, "rdf:about");
      buf->append(">\n");
      for (; i < triples.size() && triples[i].a == s; ++i) {
        std::string_view ns, local;
        TermView p = snap_.Get(triples[i].b);
        SplitForXml(p.value, &ns, &local);
        const std::string qname = ns_prefix.find(ns)->second + ":" + std::string(local);
        buf->append("    <" + qname);
        TermView o = snap_.Get(triples[i].c);
        if (!o.is_literal()) {
          node_attr(triples[i].c, "rdf:resource");
          buf->append("/>\n");
          continue;
        }
        if (!o.language.empty()) {
          buf->append(" xml:lang=\"");
          AppendXml(o.language, buf);
          buf->push_back('"');
        } else if (o.datatype != vocab::kXsdString || o.typed_string) {
          buf->append(" rdf:datatype=\"");
          AppendXml(o.datatype, buf);
          buf->push_back('"');
        }
        buf->push_back('>');
        AppendXml(o.value, buf);
        buf->append("</" + qname + ">\n");
      }
      buf->append("  </rdf:Description>\n");
      if (buf->size() > (1 << 20)) flush();
    }
    buf->append("</rdf:RDF>\n");
    return Status::Ok();
  }

  const Snapshot& snap_;
  const WriteOptions& options_;
  std::ostream* out_;
  std::vector<Prefix> prefixes_;
};

}  // namespace

Status WriteRdf(const Snapshot& snapshot, const WriteOptions& options, std::ostream* out) {
  if (options.format == RdfFormat::kAuto) {
    return InvalidArgumentError("export writes turtle, ntriples or rdfxml; choose one of them");
  }
  try {
    Writer w(snapshot, options, out);
    return w.Run();
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError("out of memory while exporting; export one graph at a time");
  }
}

namespace {

// Namespace -> prefix for the pieces' header: the fixed five and the
// prefixes loads recorded (metadata "prefix.NAME").
std::map<std::string, std::string> PieceNamespaces(const Snapshot& snap) {
  std::map<std::string, std::string> known = {{std::string(vocab::kRdf), "rdf"},
                                              {std::string(vocab::kRdfs), "rdfs"},
                                              {std::string(vocab::kOwl), "owl"},
                                              {std::string(vocab::kXsd), "xsd"},
                                              {std::string(vocab::kKnowrob), "knowrob"}};
  std::set<std::string> used = {"rdf", "rdfs", "owl", "xsd", "knowrob", "xml", "ns0"};
  for (const auto& [k, v] : snap.MetaWithPrefix("prefix.")) {
    std::string name = k.substr(7);
    if (IsLocalName(name) && !v.empty() && !known.count(v) && !used.count(name) &&
        name.find('.') == std::string::npos) {
      known[v] = name;
      used.insert(name);
    }
  }
  return known;
}

}  // namespace

std::string RdfXmlHeader(const Snapshot& snapshot, std::string_view xml_base) {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<rdf:RDF";
  for (const auto& [ns, name] : PieceNamespaces(snapshot)) {
    out.append("\n    xmlns:" + name + "=\"");
    AppendXml(ns, &out);
    out.push_back('"');
  }
  if (!xml_base.empty()) {
    out.append("\n    xml:base=\"");
    AppendXml(xml_base, &out);
    out.push_back('"');
  }
  out.append(">\n");
  return out;
}

Result<std::string> RdfXmlSubject(const Snapshot& snapshot, TermId subject, TermId graph) {
  std::vector<internal::Key> triples;
  QuadPattern pat;
  pat.s = subject;
  pat.g = graph;
  snapshot.Scan(pat, [&](const Quad& q) {
    triples.push_back(internal::Key{q.s, q.p, q.o});
    return true;
  });
  std::sort(triples.begin(), triples.end());
  triples.erase(std::unique(triples.begin(), triples.end()), triples.end());
  std::string out;
  if (triples.empty()) return out;
  const std::map<std::string, std::string> known = PieceNamespaces(snapshot);
  auto node_attr = [&](TermId id, const char* about) {
    TermView v = snapshot.Get(id);
    if (v.is_blank()) {
      out.append(" rdf:nodeID=\"b").append(std::to_string(id)).append("\"");
    } else {
      out.append(" ").append(about).append("=\"");
      AppendXml(v.value, &out);
      out.push_back('"');
    }
  };
  out.append("\n  <rdf:Description");
  node_attr(subject, "rdf:about");
  out.append(">\n");
  for (const auto& t : triples) {
    std::string_view ns, local;
    TermView p = snapshot.Get(t.b);
    if (!SplitForXml(p.value, &ns, &local)) {
      return InvalidArgumentError("RDF/XML cannot write the property <" + std::string(p.value) +
                                  "> (its IRI does not end in an XML name); save as Turtle "
                                  "(.ttl) instead");
    }
    auto k = known.find(std::string(ns));
    const std::string qname = (k != known.end() ? k->second : "ns0") + ":" + std::string(local);
    out.append("    <" + qname);
    if (k == known.end()) {
      out.append(" xmlns:ns0=\"");
      AppendXml(ns, &out);
      out.push_back('"');
    }
    TermView o = snapshot.Get(t.c);
    if (!o.is_literal()) {
      node_attr(t.c, "rdf:resource");
      out.append("/>\n");
      continue;
    }
    if (!o.language.empty()) {
      out.append(" xml:lang=\"");
      AppendXml(o.language, &out);
      out.push_back('"');
    } else if (o.datatype != vocab::kXsdString || o.typed_string) {
      out.append(" rdf:datatype=\"");
      AppendXml(o.datatype, &out);
      out.push_back('"');
    }
    out.push_back('>');
    AppendXml(o.value, &out);
    out.append("</" + qname + ">\n");
  }
  out.append("  </rdf:Description>\n");
  return out;
}

std::string RdfXmlFooter() { return "</rdf:RDF>\n"; }

}  // namespace somkb::store
