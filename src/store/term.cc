// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/term.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace somkb::store {
namespace {

void AppendEscaped(std::string_view s, std::string* out) {
  for (char c : s) {
    switch (c) {
      case '"':
        out->append("\\\"");
        break;
      case '\\':
        out->append("\\\\");
        break;
      case '\n':
        out->append("\\n");
        break;
      case '\r':
        out->append("\\r");
        break;
      case '\t':
        out->append("\\t");
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
          out->append(buf);
        } else {
          out->push_back(c);
        }
    }
  }
}

void AppendIri(std::string_view iri, std::string* out) {
  out->push_back('<');
  for (char c : iri) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u <= 0x20 || c == '<' || c == '>' || c == '"' || c == '{' || c == '}' || c == '|' ||
        c == '^' || c == '`' || c == '\\') {
      char buf[12];
      std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(u));
      out->append(buf);
    } else {
      out->push_back(c);
    }
  }
  out->push_back('>');
}

std::string NTriples(const TermView& t) {
  std::string out;
  switch (t.kind) {
    case TermKind::kIri:
      AppendIri(t.value, &out);
      break;
    case TermKind::kBlank:
      out.append("_:").append(t.value);
      break;
    case TermKind::kLiteral:
      out.push_back('"');
      AppendEscaped(t.value, &out);
      out.push_back('"');
      if (!t.language.empty()) {
        out.push_back('@');
        out.append(t.language);
      } else if (!t.datatype.empty() && (t.datatype != vocab::kXsdString || t.typed_string)) {
        out.append("^^");
        AppendIri(t.datatype, &out);
      }
      break;
  }
  return out;
}

}  // namespace

Term Term::Iri(std::string iri) { return Term{TermKind::kIri, std::move(iri), {}, {}, false}; }
Term Term::Blank(std::string label) {
  return Term{TermKind::kBlank, std::move(label), {}, {}, false};
}
Term Term::Literal(std::string lexical, std::string datatype) {
  if (datatype.empty()) datatype = std::string(vocab::kXsdString);
  return Term{TermKind::kLiteral, std::move(lexical), std::move(datatype), {}, false};
}
Term Term::TypedString(std::string lexical) {
  Term t = Literal(std::move(lexical));
  t.typed_string = true;
  return t;
}
Term Term::LangLiteral(std::string lexical, std::string language) {
  return Term{TermKind::kLiteral, std::move(lexical), std::string(vocab::kRdfLangString),
              std::move(language), false};
}
Term Term::Integer(std::int64_t v) {
  return Literal(std::to_string(v), std::string(vocab::kXsdInteger));
}
Term Term::Double(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s = ec == std::errc() ? std::string(buf, end) : std::to_string(v);
  if (std::isfinite(v) && s.find_first_of(".eEn") == std::string::npos) s += ".0";
  if (std::isinf(v)) s = v > 0 ? "INF" : "-INF";
  if (std::isnan(v)) s = "NaN";
  return Literal(std::move(s), std::string(vocab::kXsdDouble));
}
Term Term::Boolean(bool v) {
  return Literal(v ? "true" : "false", std::string(vocab::kXsdBoolean));
}

std::string Term::ToNTriples() const { return NTriples(TermView(*this)); }

Term TermView::ToTerm() const {
  return Term{kind, std::string(value), std::string(datatype), std::string(language), typed_string};
}
std::string TermView::ToNTriples() const { return NTriples(*this); }

std::optional<double> TermView::AsDouble() const {
  if (kind != TermKind::kLiteral || !language.empty()) return std::nullopt;
  bool numeric_type = datatype.substr(0, vocab::kXsd.size()) == vocab::kXsd &&
                      datatype != vocab::kXsdString && datatype != vocab::kXsdBoolean &&
                      datatype != vocab::kXsdDateTime;
  if (!numeric_type && datatype != vocab::kXsdString) return std::nullopt;
  std::string_view v = value;
  while (!v.empty() && (v.front() == ' ' || v.front() == '\t' || v.front() == '\n'))
    v.remove_prefix(1);
  while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\n'))
    v.remove_suffix(1);
  if (v.empty()) return std::nullopt;
  if (v == "INF" || v == "+INF") return HUGE_VAL;
  if (v == "-INF") return -HUGE_VAL;
  if (v.front() == '+') v.remove_prefix(1);
  double d = 0;
  auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), d);
  if (ec != std::errc() || ptr != v.data() + v.size()) return std::nullopt;
  return d;
}

TermView Canonical(const TermView& t) {
  TermView v = t;
  if (v.kind == TermKind::kLiteral && v.datatype.empty()) {
    v.datatype = v.language.empty() ? vocab::kXsdString : vocab::kRdfLangString;
  }
  if (v.kind != TermKind::kLiteral) {
    v.datatype = {};
    v.language = {};
  }
  if (v.typed_string &&
      (v.kind != TermKind::kLiteral || v.datatype != vocab::kXsdString || !v.language.empty())) {
    v.typed_string = false;
  }
  return v;
}

std::size_t HashTerm(const TermView& t) {
  // 8 bytes per step with a multiply-xorshift mix: several times faster than
  // byte-wise FNV on 60-byte IRIs, and well spread for open addressing.
  constexpr std::uint64_t kMul = 0x9E3779B97F4A7C15ull;
  std::uint64_t h = 0x243F6A8885A308D3ull ^ static_cast<std::uint64_t>(t.kind);
  auto mix = [&h](std::string_view s) {
    const char* p = s.data();
    std::size_t n = s.size();
    while (n >= 8) {
      std::uint64_t w;
      std::memcpy(&w, p, 8);
      h = (h ^ w) * kMul;
      h ^= h >> 29;
      p += 8;
      n -= 8;
    }
    std::uint64_t w = 0;
    if (n > 0) std::memcpy(&w, p, n);
    h = (h ^ w ^ (static_cast<std::uint64_t>(s.size()) << 56)) * kMul;
    h ^= h >> 31;
  };
  mix(t.value);
  if (t.kind == TermKind::kLiteral) {
    mix(t.datatype);
    mix(t.language);
    if (t.typed_string) h = (h ^ 0x5A5A5A5Au) * kMul;
  }
  h *= kMul;
  h ^= h >> 32;
  return static_cast<std::size_t>(h);
}

}  // namespace somkb::store
