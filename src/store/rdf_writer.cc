// SPDX-License-Identifier: BSD-3-Clause
//
// Turtle and N-Triples writers. Blank nodes are written as _:b<id> (their
// dictionary id), so labels are always valid and stable within one export.
#include <algorithm>
#include <vector>

#include "somkb/store/rdf_io.h"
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
        if (t.language.empty() && t.datatype != vocab::kXsdString) {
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
    if (options_.format == RdfFormat::kNTriples) {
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
  const Snapshot& snap_;
  const WriteOptions& options_;
  std::ostream* out_;
  std::vector<Prefix> prefixes_;
};

}  // namespace

Status WriteRdf(const Snapshot& snapshot, const WriteOptions& options, std::ostream* out) {
  if (options.format != RdfFormat::kTurtle && options.format != RdfFormat::kNTriples) {
    return InvalidArgumentError("export writes turtle or ntriples; choose one of them");
  }
  try {
    Writer w(snapshot, options, out);
    return w.Run();
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError("out of memory while exporting; export one graph at a time");
  }
}

}  // namespace somkb::store
