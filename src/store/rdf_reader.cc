// SPDX-License-Identifier: BSD-3-Clause
//
// RDF readers. N-Triples has its own parser here (raptor2's is about 3x
// slower, and the bulk-load figure needs the speed); Turtle and RDF/XML go
// through raptor2, which stays private to this file.
#include <fcntl.h>
#include <raptor2.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "somkb/store/rdf_io.h"

namespace somkb::store {
namespace {

constexpr std::string_view kOwlImports = "http://www.w3.org/2002/07/owl#imports";

std::string FixHint() { return "; fix the file and load it again"; }

// Receives parsed statements and puts them into the batch.
class Sink {
 public:
  Sink(WriteBatch* batch, const LoadOptions& options, LoadReport* report)
      : batch_(batch), report_(report) {
    graph_ = batch_->Intern(Term::Iri(options.graph));
    static std::atomic<std::uint64_t> counter{0};
    std::uint64_t seed =
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
        (counter++ * 0x9E3779B97F4A7C15ull);
    char buf[24];
    std::snprintf(buf, sizeof buf, "b%012llx_",
                  static_cast<unsigned long long>(seed & 0xffffffffffffull));
    blank_prefix_ = buf;
  }

  // Blank-node labels are scoped to one load: "_:x" of two files are two nodes.
  WriteBatch::Ref Node(const TermView& t) {
    if (t.kind != TermKind::kBlank) return batch_->Intern(t);
    scratch_.assign(blank_prefix_).append(t.value);
    return batch_->Intern(TermView(TermKind::kBlank, scratch_));
  }

  void Statement(const TermView& s, const TermView& p, const TermView& o, int line) {
    WriteBatch::Ref rs = Node(s);
    WriteBatch::Ref rp = batch_->Intern(p);
    WriteBatch::Ref ro = Node(o);
    batch_->Add(rs, rp, ro, graph_);
    ++report_->triples_read;
    if (p.value == kOwlImports && o.kind == TermKind::kIri) {
      report_->imports.emplace_back(o.value);
      report_->skipped.push_back(
          SkippedItem{line, "owl:imports <" + std::string(o.value) + "> recorded, not fetched"});
    }
  }

  LoadReport* report() { return report_; }

 private:
  WriteBatch* batch_;
  LoadReport* report_;
  WriteBatch::Ref graph_;
  std::string blank_prefix_;
  std::string scratch_;
};

// ---------------------------------------------------------------------------
// N-Triples

void AppendUtf8(std::uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

class NTriplesParser {
 public:
  NTriplesParser(std::string_view text, std::string_view source, Sink* sink)
      : p_(text.data()), end_(text.data() + text.size()), source_(source), sink_(sink) {}

  Status Parse() {
    while (p_ < end_) {
      SkipSpace();
      if (p_ < end_ && *p_ != '#' && *p_ != '\n' && *p_ != '\r') SOMKB_RETURN_IF_ERROR(Statement());
      SkipSpace();
      if (p_ < end_ && *p_ == '#') {
        while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
      }
      if (p_ < end_) {
        if (*p_ == '\r') ++p_;
        if (p_ < end_ && *p_ == '\n')
          ++p_;
        else if (p_ < end_ && p_[-1] != '\r')
          return Error("expected the end of the line after '.'");
        ++line_;
      }
    }
    return Status::Ok();
  }

 private:
  Status Error(const std::string& reason) const {
    return InvalidArgumentError(std::string(source_) + ":" + std::to_string(line_) + ": " + reason +
                                FixHint());
  }
  void SkipSpace() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
  }

  Status Statement() {
    TermView s, p, o;
    if (p_ < end_ && *p_ == '<') {
      SOMKB_RETURN_IF_ERROR(Iri(&s_buf_, &s));
    } else if (end_ - p_ >= 2 && p_[0] == '_' && p_[1] == ':') {
      SOMKB_RETURN_IF_ERROR(Blank(&s));
    } else {
      return Error("expected a subject (<IRI> or _:blank)");
    }
    SkipSpace();
    if (p_ >= end_ || *p_ != '<') return Error("expected a predicate <IRI>");
    SOMKB_RETURN_IF_ERROR(Iri(&p_buf_, &p));
    SkipSpace();
    if (p_ >= end_) return Error("expected an object; the file seems truncated");
    if (*p_ == '<') {
      SOMKB_RETURN_IF_ERROR(Iri(&o_buf_, &o));
    } else if (end_ - p_ >= 2 && p_[0] == '_' && p_[1] == ':') {
      SOMKB_RETURN_IF_ERROR(Blank(&o));
    } else if (*p_ == '"') {
      SOMKB_RETURN_IF_ERROR(Literal(&o));
    } else {
      return Error("expected an object (<IRI>, _:blank or \"literal\")");
    }
    SkipSpace();
    if (p_ >= end_ || *p_ != '.') return Error("expected '.' at the end of the statement");
    ++p_;
    sink_->Statement(s, p, o, line_);
    return Status::Ok();
  }

  // Parses hex digits of a \u or \U escape.
  Status Hex(int digits, std::uint32_t* cp) {
    if (end_ - p_ < digits) return Error("truncated \\u escape");
    std::uint32_t v = 0;
    for (int i = 0; i < digits; ++i) {
      char c = *p_++;
      v <<= 4;
      if (c >= '0' && c <= '9')
        v |= static_cast<std::uint32_t>(c - '0');
      else if (c >= 'a' && c <= 'f')
        v |= static_cast<std::uint32_t>(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F')
        v |= static_cast<std::uint32_t>(c - 'A' + 10);
      else
        return Error("bad hex digit in \\u escape");
    }
    if (v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF))
      return Error("\\u escape is not a Unicode code point");
    *cp = v;
    return Status::Ok();
  }

  Status Iri(std::string* buf, TermView* out) {
    const char* start = ++p_;
    bool escaped = false;
    while (p_ < end_ && *p_ != '>') {
      unsigned char c = static_cast<unsigned char>(*p_);
      if (c <= 0x20 || c == '<' || c == '"' || c == '{' || c == '}' || c == '|' || c == '^' ||
          c == '`') {
        if (c == '\n' || c == '\r')
          return Error("IRI not closed by '>' before the end of the line");
        return Error(std::string("bad IRI: character ") +
                     (c == ' ' ? std::string("' ' (space)")
                               : "'" + std::string(1, static_cast<char>(c)) + "'") +
                     " is not allowed in an IRI");
      }
      if (c == '\\') escaped = true;
      ++p_;
    }
    if (p_ >= end_) return Error("IRI not closed by '>'; the file seems truncated");
    std::string_view iri(start, static_cast<std::size_t>(p_ - start));
    ++p_;
    if (escaped) {
      buf->clear();
      for (std::size_t i = 0; i < iri.size(); ++i) {
        if (iri[i] != '\\') {
          buf->push_back(iri[i]);
          continue;
        }
        if (i + 1 >= iri.size() || (iri[i + 1] != 'u' && iri[i + 1] != 'U')) {
          return Error("bad IRI: only \\u and \\U escapes are allowed in an IRI");
        }
        const char* save = p_;
        p_ = iri.data() + i + 2;
        std::uint32_t cp = 0;
        int digits = iri[i + 1] == 'u' ? 4 : 8;
        Status st = Hex(digits, &cp);
        p_ = save;
        SOMKB_RETURN_IF_ERROR(st);
        AppendUtf8(cp, buf);
        i += 1 + static_cast<std::size_t>(digits);
      }
      iri = *buf;
    }
    // An absolute IRI starts with a scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":".
    std::size_t k = 0;
    auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
    if (iri.empty() || !alpha(iri[0]))
      return Error("bad IRI <" + std::string(iri) +
                   ">: not an absolute IRI (no scheme such as http:)");
    while (k < iri.size() && (alpha(iri[k]) || (iri[k] >= '0' && iri[k] <= '9') || iri[k] == '+' ||
                              iri[k] == '-' || iri[k] == '.'))
      ++k;
    if (k >= iri.size() || iri[k] != ':') {
      return Error("bad IRI <" + std::string(iri) +
                   ">: not an absolute IRI (no scheme such as http:)");
    }
    *out = TermView(TermKind::kIri, iri);
    return Status::Ok();
  }

  Status Blank(TermView* out) {
    p_ += 2;
    const char* start = p_;
    while (p_ < end_) {
      unsigned char c = static_cast<unsigned char>(*p_);
      bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '_' || c == '-' || c == '.' || c >= 0x80;
      if (!ok) break;
      ++p_;
    }
    while (p_ > start && p_[-1] == '.') --p_;  // a label never ends with '.'
    if (p_ == start) return Error("empty blank-node label after '_:'");
    *out =
        TermView(TermKind::kBlank, std::string_view(start, static_cast<std::size_t>(p_ - start)));
    return Status::Ok();
  }

  Status Literal(TermView* out) {
    const char* start = ++p_;
    bool escaped = false;
    while (p_ < end_ && *p_ != '"') {
      if (*p_ == '\n' || *p_ == '\r')
        return Error("string literal not closed by '\"' before the end of the line");
      if (*p_ == '\\') {
        escaped = true;
        ++p_;
        if (p_ >= end_) break;
      }
      ++p_;
    }
    if (p_ >= end_) return Error("string literal not closed by '\"'; the file seems truncated");
    std::string_view lex(start, static_cast<std::size_t>(p_ - start));
    ++p_;
    if (escaped) {
      lit_buf_.clear();
      const char* save = p_;
      for (std::size_t i = 0; i < lex.size(); ++i) {
        if (lex[i] != '\\') {
          lit_buf_.push_back(lex[i]);
          continue;
        }
        char e = lex[++i];
        switch (e) {
          case 't':
            lit_buf_.push_back('\t');
            break;
          case 'b':
            lit_buf_.push_back('\b');
            break;
          case 'n':
            lit_buf_.push_back('\n');
            break;
          case 'r':
            lit_buf_.push_back('\r');
            break;
          case 'f':
            lit_buf_.push_back('\f');
            break;
          case '"':
            lit_buf_.push_back('"');
            break;
          case '\'':
            lit_buf_.push_back('\'');
            break;
          case '\\':
            lit_buf_.push_back('\\');
            break;
          case 'u':
          case 'U': {
            int digits = e == 'u' ? 4 : 8;
            if (lex.size() - i - 1 < static_cast<std::size_t>(digits)) {
              p_ = save;
              return Error("bad literal: truncated \\u escape");
            }
            p_ = lex.data() + i + 1;
            std::uint32_t cp = 0;
            Status st = Hex(digits, &cp);
            p_ = save;
            SOMKB_RETURN_IF_ERROR(st);
            AppendUtf8(cp, &lit_buf_);
            i += static_cast<std::size_t>(digits);
            break;
          }
          default:
            return Error(std::string("bad literal: unknown escape \\") + e);
        }
      }
      lex = lit_buf_;
    }
    TermView lit(TermKind::kLiteral, lex, vocab::kXsdString);
    if (end_ - p_ >= 2 && p_[0] == '^' && p_[1] == '^') {
      p_ += 2;
      if (p_ >= end_ || *p_ != '<')
        return Error("bad literal: expected a datatype <IRI> after '^^'");
      TermView dt;
      SOMKB_RETURN_IF_ERROR(Iri(&dt_buf_, &dt));
      lit.datatype = dt.value;
      lit.typed_string = dt.value == vocab::kXsdString;
    } else if (p_ < end_ && *p_ == '@') {
      const char* ls = ++p_;
      while (p_ < end_ && ((*p_ >= 'a' && *p_ <= 'z') || (*p_ >= 'A' && *p_ <= 'Z') ||
                           (p_ > ls && ((*p_ >= '0' && *p_ <= '9') || *p_ == '-'))))
        ++p_;
      if (p_ == ls || p_[-1] == '-') return Error("bad literal: bad language tag after '@'");
      lit.language = std::string_view(ls, static_cast<std::size_t>(p_ - ls));
      lit.datatype = vocab::kRdfLangString;
    }
    *out = lit;
    return Status::Ok();
  }

  const char* p_;
  const char* end_;
  std::string_view source_;
  Sink* sink_;
  int line_ = 1;
  std::string s_buf_, p_buf_, o_buf_, dt_buf_, lit_buf_;
};

// ---------------------------------------------------------------------------
// raptor2 (Turtle, RDF/XML)

struct RaptorContext {
  Sink* sink = nullptr;
  raptor_parser* parser = nullptr;
  std::string source;
  bool failed = false;
  int error_line = 0;
  std::string error;
  std::string s, p, o, dt;
};

int RaptorLine(raptor_parser* parser) {
  raptor_locator* loc = parser ? raptor_parser_get_locator(parser) : nullptr;
  return loc ? loc->line : 0;
}

void OnRaptorLog(void* user, raptor_log_message* msg) {
  auto* ctx = static_cast<RaptorContext*>(user);
  int line = msg->locator ? msg->locator->line : RaptorLine(ctx->parser);
  std::string text = msg->text ? msg->text : "unknown error";
  if (msg->level >= RAPTOR_LOG_LEVEL_ERROR) {
    if (!ctx->failed) {
      ctx->failed = true;
      ctx->error_line = line;
      ctx->error = text;
    }
    if (ctx->parser) raptor_parser_parse_abort(ctx->parser);
  } else if (msg->level == RAPTOR_LOG_LEVEL_WARN) {
    ctx->sink->report()->skipped.push_back(SkippedItem{line, "parser warning: " + text});
  }
}

TermView FromRaptor(raptor_term* t, std::string* buf, std::string* dt_buf) {
  switch (t->type) {
    case RAPTOR_TERM_TYPE_URI: {
      size_t len = 0;
      unsigned char* s = raptor_uri_as_counted_string(t->value.uri, &len);
      buf->assign(reinterpret_cast<const char*>(s), len);
      return TermView(TermKind::kIri, *buf);
    }
    case RAPTOR_TERM_TYPE_BLANK:
      buf->assign(reinterpret_cast<const char*>(t->value.blank.string), t->value.blank.string_len);
      return TermView(TermKind::kBlank, *buf);
    case RAPTOR_TERM_TYPE_LITERAL: {
      const auto& lit = t->value.literal;
      buf->assign(reinterpret_cast<const char*>(lit.string), lit.string_len);
      TermView v(TermKind::kLiteral, *buf, vocab::kXsdString);
      if (lit.language != nullptr && lit.language_len > 0) {
        v.language =
            std::string_view(reinterpret_cast<const char*>(lit.language), lit.language_len);
        v.datatype = vocab::kRdfLangString;
      } else if (lit.datatype != nullptr) {
        size_t len = 0;
        unsigned char* s = raptor_uri_as_counted_string(lit.datatype, &len);
        dt_buf->assign(reinterpret_cast<const char*>(s), len);
        v.datatype = *dt_buf;
        v.typed_string = v.datatype == vocab::kXsdString;
      }
      return v;
    }
    default:
      return TermView(TermKind::kBlank, "unknown");
  }
}

void OnRaptorStatement(void* user, raptor_statement* st) {
  auto* ctx = static_cast<RaptorContext*>(user);
  if (ctx->failed) return;
  std::string dt_unused;
  TermView s = FromRaptor(st->subject, &ctx->s, &dt_unused);
  TermView p = FromRaptor(st->predicate, &ctx->p, &dt_unused);
  TermView o = FromRaptor(st->object, &ctx->o, &ctx->dt);
  ctx->sink->Statement(s, p, o, RaptorLine(ctx->parser));
}

void OnRaptorNamespace(void* user, raptor_namespace* ns) {
  auto* ctx = static_cast<RaptorContext*>(user);
  const unsigned char* prefix = raptor_namespace_get_prefix(ns);
  raptor_uri* uri = raptor_namespace_get_uri(ns);
  if (uri == nullptr) return;
  ctx->sink->report()->prefixes[prefix ? reinterpret_cast<const char*>(prefix) : ""] =
      reinterpret_cast<const char*>(raptor_uri_as_string(uri));
}

Status ParseWithRaptor(std::string_view text,
                       std::string_view source,
                       const char* syntax,
                       const std::string& base,
                       Sink* sink,
                       int* error_line = nullptr,
                       std::string* error_reason = nullptr) {
  RaptorContext ctx;
  ctx.sink = sink;
  ctx.source = std::string(source);
  raptor_world* world = raptor_new_world();
  if (world == nullptr) return InternalError("cannot start the RDF parser (raptor2)");
  raptor_world_set_log_handler(world, &ctx, OnRaptorLog);
  if (raptor_world_open(world) != 0) {
    raptor_free_world(world);
    return InternalError("cannot start the RDF parser (raptor2)");
  }
  raptor_parser* parser = raptor_new_parser(world, syntax);
  if (parser == nullptr) {
    raptor_free_world(world);
    return InternalError(std::string("raptor2 has no '") + syntax + "' parser");
  }
  ctx.parser = parser;
  raptor_parser_set_statement_handler(parser, &ctx, OnRaptorStatement);
  raptor_parser_set_namespace_handler(parser, &ctx, OnRaptorNamespace);
  raptor_uri* base_uri =
      raptor_new_uri(world, reinterpret_cast<const unsigned char*>(base.c_str()));
  int rc = raptor_parser_parse_start(parser, base_uri);
  const auto* data = reinterpret_cast<const unsigned char*>(text.data());
  std::size_t left = text.size();
  const std::size_t kChunk = 1 << 16;
  while (rc == 0 && !ctx.failed) {
    std::size_t n = std::min(left, kChunk);
    bool last = n == left;
    rc = raptor_parser_parse_chunk(parser, data, n, last ? 1 : 0);
    data += n;
    left -= n;
    if (last) break;
  }
  raptor_free_uri(base_uri);
  raptor_free_parser(parser);
  raptor_free_world(world);
  if (ctx.failed || rc != 0) {
    std::string reason = ctx.failed ? ctx.error : "syntax error";
    if (error_line != nullptr) *error_line = ctx.error_line;
    if (error_reason != nullptr) *error_reason = reason;
    return InvalidArgumentError(std::string(source) + ":" + std::to_string(ctx.error_line) + ": " +
                                reason + FixHint());
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------
// RDF/XML recovery. SWI-Prolog's semweb reads past an element that raptor2
// rejects (KnowRob map add-ons have property elements directly under rdf:RDF);
// here the offending child of rdf:RDF is blanked and the text parsed again, so
// everything else in the file is read and the load stays one batch.

struct XmlChild {
  std::size_t begin = 0, end = 0;  // byte span of the element, end exclusive
  int first_line = 0, last_line = 0;
  std::string head;  // the start tag, shortened, for the warning
};

// The element children of the root element, or nullopt when the text is not
// well-formed enough to tell them apart (or the root is not rdf:RDF): such a
// file is rejected as before, not repaired.
std::optional<std::vector<XmlChild>> TopLevelElements(std::string_view t) {
  std::vector<XmlChild> out;
  std::vector<std::string_view> open;
  int line = 1;
  std::size_t i = 0;
  auto advance_to = [&](std::size_t j) {
    for (; i < j && i < t.size(); ++i)
      if (t[i] == '\n') ++line;
  };
  auto skip_past = [&](std::string_view close) {
    std::size_t j = t.find(close, i);
    if (j == std::string_view::npos) return false;
    advance_to(j + close.size());
    return true;
  };
  bool root_seen = false;
  while (i < t.size()) {
    std::size_t lt = t.find('<', i);
    if (lt == std::string_view::npos) break;
    advance_to(lt);
    std::string_view rest = t.substr(i);
    if (rest.rfind("<!--", 0) == 0) {
      if (!skip_past("-->")) return std::nullopt;
    } else if (rest.rfind("<![CDATA[", 0) == 0) {
      if (!skip_past("]]>")) return std::nullopt;
    } else if (rest.rfind("<?", 0) == 0) {
      if (!skip_past("?>")) return std::nullopt;
    } else if (rest.rfind("<!", 0) == 0) {  // DOCTYPE, maybe with an internal subset
      int depth = 0;
      std::size_t j = i + 2;
      for (; j < t.size(); ++j) {
        if (t[j] == '[') ++depth;
        if (t[j] == ']') --depth;
        if (t[j] == '>' && depth <= 0) break;
      }
      if (j >= t.size()) return std::nullopt;
      advance_to(j + 1);
    } else {
      bool closing = rest.size() > 1 && rest[1] == '/';
      std::size_t n = i + (closing ? 2 : 1);
      std::size_t name_end = n;
      while (name_end < t.size() && !std::isspace(static_cast<unsigned char>(t[name_end])) &&
             t[name_end] != '>' && t[name_end] != '/')
        ++name_end;
      std::string_view name = t.substr(n, name_end - n);
      if (name.empty()) return std::nullopt;
      std::size_t j = name_end;
      char quote = 0;
      for (; j < t.size(); ++j) {
        if (quote != 0) {
          if (t[j] == quote) quote = 0;
        } else if (t[j] == '"' || t[j] == '\'') {
          quote = t[j];
        } else if (t[j] == '>') {
          break;
        } else if (t[j] == '<') {
          return std::nullopt;
        }
      }
      if (j >= t.size()) return std::nullopt;
      bool self_closing = !closing && t[j - 1] == '/';
      std::size_t start = i;
      int start_line = line;
      advance_to(j + 1);
      if (closing) {
        if (open.empty() || open.back() != name) return std::nullopt;
        open.pop_back();
        if (open.size() == 1) {
          out.back().end = i;
          out.back().last_line = line;
        }
        if (open.empty()) break;
      } else {
        if (open.empty()) {
          if (root_seen) return std::nullopt;
          root_seen = true;
          std::size_t colon = name.find(':');
          if (name.substr(colon == std::string_view::npos ? 0 : colon + 1) != "RDF")
            return std::nullopt;
        } else if (open.size() == 1) {
          XmlChild c;
          c.begin = start;
          c.end = i;
          c.first_line = start_line;
          c.last_line = line;
          std::string_view tag = t.substr(start, j + 1 - start);
          c.head.reserve(std::min<std::size_t>(tag.size(), 120));
          for (char ch : tag.substr(0, 120)) c.head.push_back(ch == '\n' || ch == '\t' ? ' ' : ch);
          if (tag.size() > 120) c.head += "...";
          out.push_back(std::move(c));
        }
        if (!self_closing) open.push_back(name);
      }
    }
  }
  if (!root_seen || !open.empty()) return std::nullopt;
  return out;
}

RdfFormat Sniff(std::string_view text) {
  std::string_view head = text.substr(0, 4096);
  std::size_t i = 0;
  while (i < head.size() && (head[i] == ' ' || head[i] == '\n' || head[i] == '\r' ||
                             head[i] == '\t' || static_cast<unsigned char>(head[i]) == 0xEF ||
                             static_cast<unsigned char>(head[i]) == 0xBB ||
                             static_cast<unsigned char>(head[i]) == 0xBF))
    ++i;
  head = head.substr(i);
  if (head.rfind("<?xml", 0) == 0 || head.rfind("<rdf:RDF", 0) == 0 ||
      head.rfind("<!DOCTYPE", 0) == 0)
    return RdfFormat::kRdfXml;
  return RdfFormat::kTurtle;  // Turtle is a superset of N-Triples
}

}  // namespace

RdfFormat FormatFromPath(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".nt") return RdfFormat::kNTriples;
  if (ext == ".ttl" || ext == ".n3") return RdfFormat::kTurtle;
  if (ext == ".owl" || ext == ".rdf" || ext == ".xml") return RdfFormat::kRdfXml;
  return RdfFormat::kAuto;
}

std::string_view FormatName(RdfFormat format) {
  switch (format) {
    case RdfFormat::kNTriples:
      return "ntriples";
    case RdfFormat::kTurtle:
      return "turtle";
    case RdfFormat::kRdfXml:
      return "rdfxml";
    default:
      return "auto";
  }
}

std::optional<RdfFormat> ParseFormatName(std::string_view name) {
  if (name == "ntriples" || name == "nt") return RdfFormat::kNTriples;
  if (name == "turtle" || name == "ttl") return RdfFormat::kTurtle;
  if (name == "rdfxml" || name == "xml" || name == "owl") return RdfFormat::kRdfXml;
  if (name == "auto") return RdfFormat::kAuto;
  return std::nullopt;
}

Result<LoadReport> ParseRdfString(std::string_view text,
                                  std::string_view source_name,
                                  const LoadOptions& options,
                                  WriteBatch* batch) {
  if (options.graph.empty() || options.graph.find(':') == std::string::npos) {
    return InvalidArgumentError("graph '" + options.graph +
                                "' is not an IRI; give a graph IRI such as " +
                                std::string(kAssertionGraph));
  }
  std::string_view head = text.substr(0, 1 << 16);
  if (head.find('\0') != std::string_view::npos) {
    return InvalidArgumentError(
        std::string(source_name) +
        ":1: this is a binary file, not RDF (N-Triples, Turtle or RDF/XML); "
        "give an RDF text file");
  }
  LoadReport report;
  report.format = options.format == RdfFormat::kAuto ? Sniff(text) : options.format;
  if (report.format == RdfFormat::kTurtle &&
      text.size() > std::min(options.max_turtle_bytes, kMaxTurtleBytes)) {
    return InvalidArgumentError(
        std::string(source_name) + ": a Turtle text of " + std::to_string(text.size()) +
        " bytes is longer than the Turtle parser takes at once (" +
        std::to_string(std::min(options.max_turtle_bytes, kMaxTurtleBytes)) +
        " bytes); split it at statement ends into several tells or files of less than that "
        "(each one commit), or give it as N-Triples (.nt), which is read without this limit");
  }
  WriteBatch local;
  try {
    if (report.format == RdfFormat::kNTriples) {
      Sink sink(&local, options, &report);
      NTriplesParser parser(text, source_name, &sink);
      SOMKB_RETURN_IF_ERROR(parser.Parse());
    } else {
      std::string base =
          options.base_iri.empty() ? "file:///" + std::string(source_name) : options.base_iri;
      const bool xml = report.format == RdfFormat::kRdfXml;
      const char* syntax = xml ? "rdfxml" : "turtle";
      // Each repair costs a full parse; a file needing more is not a quirk.
      constexpr int kMaxRepairs = 256;
      std::string repaired;
      std::string_view current = text;
      std::optional<std::vector<XmlChild>> children;
      std::vector<bool> blanked;
      std::vector<SkippedItem> dropped;
      for (int attempt = 0;; ++attempt) {
        LoadReport r;
        r.format = report.format;
        WriteBatch b;
        Sink sink(&b, options, &r);
        int error_line = 0;
        std::string reason;
        Status st =
            ParseWithRaptor(current, source_name, syntax, base, &sink, &error_line, &reason);
        if (st.ok()) {
          r.skipped.insert(r.skipped.begin(), dropped.begin(), dropped.end());
          report = std::move(r);
          local = std::move(b);
          break;
        }
        if (!xml || attempt >= kMaxRepairs) return st;
        if (!children) {
          children = TopLevelElements(text);
          if (!children) return st;
          blanked.assign(children->size(), false);
        }
        std::size_t k = 0;
        while (k < children->size() && !((*children)[k].first_line <= error_line &&
                                         error_line <= (*children)[k].last_line && !blanked[k]))
          ++k;
        if (k == children->size()) return st;
        const XmlChild& c = (*children)[k];
        if (repaired.empty()) repaired.assign(text);
        for (std::size_t i = c.begin; i < c.end; ++i)
          if (repaired[i] != '\n') repaired[i] = ' ';
        current = repaired;
        blanked[k] = true;
        dropped.push_back(SkippedItem{
            c.first_line, "dropped " + c.head + " under rdf:RDF (" + reason +
                              "); the rest of the file was read, as SWI-Prolog's rdf_load does"});
      }
    }
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError(std::string(source_name) +
                                  ": out of memory while parsing; split the file");
  }
  // Only a file that parsed completely reaches the caller's batch.
  if (batch->empty() && batch->local_term_count() == 0) {
    *batch = std::move(local);
  } else {
    std::vector<WriteBatch::Ref> map(local.local_term_count());
    for (std::size_t i = 0; i < map.size(); ++i) map[i] = batch->Intern(local.local_term(i));
    auto m = [&](WriteBatch::Ref r) {
      return (r & WriteBatch::kLocalBit) ? map[r & ~WriteBatch::kLocalBit] : r;
    };
    for (const auto& op : local.ops()) batch->Add(m(op.s), m(op.p), m(op.o), m(op.g));
  }
  return report;
}

Result<LoadReport> ParseRdfFile(const std::filesystem::path& file,
                                const LoadOptions& options,
                                WriteBatch* batch) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    return NotFoundError(file.string() + ": no such file; check the path");
  }
  if (std::filesystem::is_directory(file, ec)) {
    return InvalidArgumentError(file.string() + " is a directory; give an RDF file");
  }
  // Mapped, not copied: a 1M-triple file is ~150 MB.
  int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return IOError(file.string() + ": cannot read the file (" + std::strerror(errno) +
                   "); check its permissions");
  struct stat sb {};
  if (::fstat(fd, &sb) != 0) {
    ::close(fd);
    return IOError(file.string() + ": cannot read the file; check its permissions");
  }
  std::size_t size = static_cast<std::size_t>(sb.st_size);
  void* map = size > 0 ? ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0) : nullptr;
  ::close(fd);
  if (size > 0 && map == MAP_FAILED)
    return IOError(file.string() + ": cannot map the file into memory; check it is a regular file");
  if (size > 0) ::madvise(map, size, MADV_SEQUENTIAL);
  struct Unmap {
    void* p;
    std::size_t n;
    ~Unmap() {
      if (p != nullptr) ::munmap(p, n);
    }
  } unmap{size > 0 ? map : nullptr, size};
  std::string_view text(size > 0 ? static_cast<const char*>(map) : "", size);
  LoadOptions o = options;
  if (o.format == RdfFormat::kAuto) o.format = FormatFromPath(file);
  if (o.base_iri.empty()) {
    std::filesystem::path abs = std::filesystem::absolute(file, ec);
    o.base_iri = "file://" + (ec ? file.string() : abs.string());
  }
  return ParseRdfString(text, file.string(), o, batch);
}

Result<LoadReport> LoadRdfFile(TripleStore* store,
                               const std::filesystem::path& file,
                               const LoadOptions& options) {
  WriteBatch batch;
  SOMKB_ASSIGN_OR_RETURN(LoadReport report, ParseRdfFile(file, options, &batch));
  for (const auto& [name, ns] : report.prefixes) batch.PutMeta("prefix." + name, ns);
  std::uint64_t before = store->GetSnapshot().size();
  SOMKB_RETURN_IF_ERROR(store->Commit(batch).WithContext("loading " + file.string()));
  std::uint64_t after = store->GetSnapshot().size();
  report.triples_added = after > before ? after - before : 0;
  return report;
}

}  // namespace somkb::store
