// SPDX-License-Identifier: BSD-3-Clause
#include "engine/reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <unordered_map>

#include "engine/atom_table.h"

namespace somkb::engine::internal {
namespace {

enum class Tok {
  kName,   // atom name (text)
  kQName,  // quoted atom
  kVar,
  kInt,
  kFloat,
  kString,     // "..."
  kBackQuote,  // `...`
  kPunct,      // ( ) [ ] { } , |
  kOpenCT,     // '(' right after a name: functional notation
  kEnd,        // end '.'
  kEOF,
};

struct Token {
  Tok kind = Tok::kEOF;
  std::string text;
  int64_t ival = 0;
  double fval = 0;
  bool layout_before = false;
  int line = 0;
  int col = 0;
};

struct ParseError {
  int line;
  int col;
  std::string message;
  bool incomplete = false;  // SyntaxError::incomplete
};

bool IsSymbolCh(char c) {
  switch (c) {
    case '+':
    case '-':
    case '*':
    case '/':
    case '\\':
    case '^':
    case '<':
    case '>':
    case '=':
    case '~':
    case ':':
    case '.':
    case '?':
    case '@':
    case '#':
    case '&':
    case '$':
      return true;
    default:
      return false;
  }
}
bool IsAlnumCh(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         static_cast<unsigned char>(c) >= 0x80;
}
bool IsLower(char c) { return c >= 'a' && c <= 'z'; }
bool IsUpper(char c) { return (c >= 'A' && c <= 'Z') || c == '_'; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

void AppendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// Decodes one UTF-8 code point from s at i (advancing i).
uint32_t DecodeUtf8(std::string_view s, size_t& i) {
  unsigned char c = static_cast<unsigned char>(s[i++]);
  if (c < 0x80) return c;
  int extra = c >= 0xF0 ? 3 : c >= 0xE0 ? 2 : c >= 0xC0 ? 1 : 0;
  uint32_t cp = c & (0x3F >> extra);
  for (int k = 0; k < extra && i < s.size(); ++k)
    cp = (cp << 6) | (static_cast<unsigned char>(s[i++]) & 0x3F);
  return cp;
}

}  // namespace

struct Reader::Impl {
  Reader& r;
  Store& store;
  ReadTerm* out;
  Token tok;  // current token
  bool have = false;
  std::unordered_map<std::string, Cell> vars;
  std::unordered_map<std::string, int> var_count;
  int depth = 0;

  [[noreturn]] void Fail(const std::string& msg, const Token& at) {
    throw ParseError{at.line, at.col, msg};
  }
  [[noreturn]] void FailHere(const std::string& msg) { throw ParseError{r.line_, r.col_, msg}; }
  // The text ended inside a term.
  [[noreturn]] void FailIncomplete(const std::string& msg, int line, int col) {
    throw ParseError{line, col, msg, true};
  }

  char Peek(size_t k = 0) const { return r.pos_ + k < r.text_.size() ? r.text_[r.pos_ + k] : '\0'; }
  bool Eof(size_t k = 0) const { return r.pos_ + k >= r.text_.size(); }
  char Get() {
    char c = r.text_[r.pos_++];
    if (c == '\n') {
      ++r.line_;
      r.col_ = 1;
    } else {
      ++r.col_;
    }
    return c;
  }

  // Skips layout and comments; returns true if any was skipped.
  bool SkipLayout() {
    bool any = false;
    while (!Eof()) {
      char c = Peek();
      if (IsSpace(c)) {
        Get();
        any = true;
      } else if (c == '%') {
        while (!Eof() && Peek() != '\n') Get();
        any = true;
      } else if (c == '/' && Peek(1) == '*') {
        int line = r.line_, col = r.col_;
        Get();
        Get();
        while (!Eof() && !(Peek() == '*' && Peek(1) == '/')) Get();
        if (Eof()) FailIncomplete("unterminated block comment", line, col);
        Get();
        Get();
        any = true;
      } else {
        break;
      }
    }
    return any;
  }

  // Reads an escape sequence after '\' inside a quoted item; appends to out.
  // Returns false for a line continuation (nothing appended).
  bool ReadEscape(std::string& buf) {
    if (Eof()) FailIncomplete("unterminated quoted item", r.line_, r.col_);
    char c = Get();
    switch (c) {
      case 'n':
        buf.push_back('\n');
        return true;
      case 't':
        buf.push_back('\t');
        return true;
      case 'r':
        buf.push_back('\r');
        return true;
      case 'a':
        buf.push_back('\a');
        return true;
      case 'b':
        buf.push_back('\b');
        return true;
      case 'f':
        buf.push_back('\f');
        return true;
      case 'v':
        buf.push_back('\v');
        return true;
      case 'e':
        buf.push_back('\x1b');
        return true;
      case 's':
        buf.push_back(' ');
        return true;
      case '0':
      case '1':
      case '2':
      case '3':
      case '4':
      case '5':
      case '6':
      case '7': {
        uint32_t v = static_cast<uint32_t>(c - '0');
        while (!Eof() && Peek() >= '0' && Peek() <= '7')
          v = v * 8 + static_cast<uint32_t>(Get() - '0');
        if (!Eof() && Peek() == '\\') Get();
        AppendUtf8(buf, v);
        return true;
      }
      case 'x': {
        uint32_t v = 0;
        int n = 0;
        while (!Eof() && std::isxdigit(static_cast<unsigned char>(Peek()))) {
          char h = Get();
          v = v * 16 + static_cast<uint32_t>(IsDigit(h) ? h - '0' : (std::tolower(h) - 'a' + 10));
          ++n;
        }
        if (n == 0) FailHere("bad \\x escape: expected hexadecimal digits");
        if (!Eof() && Peek() == '\\') Get();
        AppendUtf8(buf, v);
        return true;
      }
      case 'u':
      case 'U': {
        int n = c == 'u' ? 4 : 8;
        uint32_t v = 0;
        for (int k = 0; k < n; ++k) {
          if (Eof() || !std::isxdigit(static_cast<unsigned char>(Peek())))
            FailHere("bad \\u escape");
          char h = Get();
          v = v * 16 + static_cast<uint32_t>(IsDigit(h) ? h - '0' : (std::tolower(h) - 'a' + 10));
        }
        AppendUtf8(buf, v);
        return true;
      }
      case '\n':
        return false;
      case '\\':
      case '\'':
      case '"':
      case '`':
        buf.push_back(c);
        return true;
      default: {
        std::string msg = "undefined escape sequence \\";
        msg.push_back(c);
        FailHere(msg);
      }
    }
  }

  std::string ReadQuoted(char q) {
    std::string s;
    int line = r.line_, col = r.col_;
    Get();  // opening quote
    while (true) {
      if (Eof()) FailIncomplete("unterminated quoted item (missing closing quote)", line, col);
      char c = Get();
      if (c == q) {
        if (Peek() == q) {
          Get();
          s.push_back(q);
          continue;
        }
        return s;
      }
      if (c == '\\') {
        ReadEscape(s);
        continue;
      }
      if (c == '\n' && q == '\'') {
        // SWI accepts newlines in quoted atoms; keep them.
      }
      s.push_back(c);
    }
  }

  void ReadNumber(Token& t) {
    size_t start = r.pos_;
    if (Peek() == '0' && Peek(1) == '\'') {
      Get();
      Get();
      // 0'c: character code. 0''' and 0'' both give the quote.
      if (Peek() == '\\') {
        Get();
        std::string s;
        if (!ReadEscape(s)) FailHere("bad character code after 0'");
        size_t i = 0;
        t.kind = Tok::kInt;
        t.ival = DecodeUtf8(s, i);
        return;
      }
      if (Peek() == '\'' && Peek(1) == '\'') {
        Get();
        Get();
        t.kind = Tok::kInt;
        t.ival = '\'';
        return;
      }
      if (Eof()) FailHere("end of text after 0'");
      size_t i = r.pos_;
      uint32_t cp = DecodeUtf8(r.text_, i);
      while (r.pos_ < i) Get();
      t.kind = Tok::kInt;
      t.ival = cp;
      return;
    }
    int base = 10;
    if (Peek() == '0' && (Peek(1) == 'x' || Peek(1) == 'o' || Peek(1) == 'b')) {
      char b = Peek(1);
      int nb = b == 'x' ? 16 : b == 'o' ? 8 : 2;
      auto digit_ok = [&](char c) {
        int v = IsDigit(c)                                    ? c - '0'
                : std::isalpha(static_cast<unsigned char>(c)) ? std::tolower(c) - 'a' + 10
                                                              : 99;
        return v < nb;
      };
      if (digit_ok(Peek(2))) {
        base = nb;
        Get();
        Get();
        uint64_t v = 0;
        while (!Eof() && digit_ok(Peek())) {
          char c = Get();
          int d = IsDigit(c) ? c - '0' : std::tolower(c) - 'a' + 10;
          if (v > (static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) -
                   static_cast<uint64_t>(d)) /
                      static_cast<uint64_t>(base)) {
            FailHere("integer too large (integers are 64-bit)");
          }
          v = v * static_cast<uint64_t>(base) + static_cast<uint64_t>(d);
        }
        t.kind = Tok::kInt;
        t.ival = static_cast<int64_t>(v);
        return;
      }
    }
    while (!Eof() && (IsDigit(Peek()) || (Peek() == '_' && IsDigit(Peek(1))))) Get();
    bool is_float = false;
    if (Peek() == '.' && IsDigit(Peek(1))) {
      is_float = true;
      Get();
      while (!Eof() && IsDigit(Peek())) Get();
    }
    if ((Peek() == 'e' || Peek() == 'E') &&
        (IsDigit(Peek(1)) || ((Peek(1) == '+' || Peek(1) == '-') && IsDigit(Peek(2))))) {
      is_float = true;
      Get();
      if (Peek() == '+' || Peek() == '-') Get();
      while (!Eof() && IsDigit(Peek())) Get();
    }
    std::string text;
    for (size_t i = start; i < r.pos_; ++i) {
      if (r.text_[i] != '_') text.push_back(r.text_[i]);
    }
    if (is_float) {
      t.kind = Tok::kFloat;
      t.fval = std::strtod(text.c_str(), nullptr);
      // 1.0Inf, 1.5NaN
      if (Peek() == 'I' && r.text_.substr(r.pos_, 3) == "Inf") {
        for (int k = 0; k < 3; ++k) Get();
        t.fval = std::numeric_limits<double>::infinity();
      } else if (Peek() == 'N' && r.text_.substr(r.pos_, 3) == "NaN") {
        for (int k = 0; k < 3; ++k) Get();
        t.fval = std::numeric_limits<double>::quiet_NaN();
      }
      return;
    }
    errno = 0;
    char* end = nullptr;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (errno == ERANGE) FailHere("integer too large (integers are 64-bit)");
    t.kind = Tok::kInt;
    t.ival = v;
  }

  void Lex(Token& t) {
    t = Token{};
    t.layout_before = SkipLayout();
    t.line = r.line_;
    t.col = r.col_;
    if (Eof()) {
      t.kind = Tok::kEOF;
      return;
    }
    char c = Peek();
    if (IsDigit(c)) {
      ReadNumber(t);
      return;
    }
    if (IsUpper(c)) {
      while (!Eof() && IsAlnumCh(Peek())) t.text.push_back(Get());
      t.kind = Tok::kVar;
      return;
    }
    if (IsLower(c) || static_cast<unsigned char>(c) >= 0x80) {
      while (!Eof() && IsAlnumCh(Peek())) t.text.push_back(Get());
      t.kind = Tok::kName;
      return;
    }
    switch (c) {
      case '\'':
        t.text = ReadQuoted('\'');
        t.kind = Tok::kQName;
        return;
      case '"':
        t.text = ReadQuoted('"');
        t.kind = Tok::kString;
        return;
      case '`':
        t.text = ReadQuoted('`');
        t.kind = Tok::kBackQuote;
        return;
      case '(':
      case ')':
      case '[':
      case ']':
      case '{':
      case '}':
      case ',':
      case '|':
        Get();
        if (c == '|' && Peek() == '|') {
          Get();
          t.kind = Tok::kName;
          t.text.assign(2, '|');
          return;
        }
        t.kind = Tok::kPunct;
        t.text = std::string(1, c);
        return;
      case '!':
        Get();
        t.kind = Tok::kName;
        t.text.assign(1, '!');
        return;
      case ';':
        Get();
        t.kind = Tok::kName;
        t.text.assign(1, ';');
        return;
      default:
        break;
    }
    if (c == '.' && (Eof(1) || IsSpace(Peek(1)) || Peek(1) == '%')) {
      Get();
      t.kind = Tok::kEnd;
      return;
    }
    if (IsSymbolCh(c)) {
      while (!Eof() && IsSymbolCh(Peek())) t.text.push_back(Get());
      t.kind = Tok::kName;
      return;
    }
    std::string msg = "illegal character '";
    msg.push_back(c);
    msg += "'";
    FailHere(msg);
  }

  const Token& Cur() {
    if (!have) {
      Lex(tok);
      have = true;
      // A '(' directly after a name (no layout) opens an argument list.
    }
    return tok;
  }
  void Advance() { have = false; }
  bool IsPunct(const Token& t, char c) const {
    return (t.kind == Tok::kPunct) && t.text.size() == 1 && t.text[0] == c;
  }

  Cell MakeVar(const std::string& name) {
    if (name == "_") {
      uint64_t idx = store.size();
      store.push_back(MakeRef(idx));
      return MakeRef(idx);
    }
    auto it = vars.find(name);
    ++var_count[name];
    if (it != vars.end()) return it->second;
    uint64_t idx = store.size();
    store.push_back(MakeRef(idx));
    Cell v = MakeRef(idx);
    vars.emplace(name, v);
    out->var_names.emplace_back(name, v);
    return v;
  }

  Cell MakeCompound(AtomId name, const std::vector<Cell>& args) {
    uint64_t base = store.size();
    store.push_back(MakeFunctorCell(name, static_cast<uint32_t>(args.size())));
    for (const Cell& a : args) store.push_back(a);
    return MakeStrCell(base);
  }

  Cell MakeText(const std::string& text, DoubleQuotes mode) {
    switch (mode) {
      case DoubleQuotes::kString:
        return PushString(store, text);
      case DoubleQuotes::kAtom:
        return MakeAtomCell(Intern(text));
      case DoubleQuotes::kCodes:
      case DoubleQuotes::kChars: {
        std::vector<Cell> items;
        size_t i = 0;
        while (i < text.size()) {
          size_t s = i;
          uint32_t cp = DecodeUtf8(text, i);
          items.push_back(mode == DoubleQuotes::kCodes
                              ? MakeIntCell(cp)
                              : MakeAtomCell(Intern(text.substr(s, i - s))));
        }
        Cell list = MakeAtomCell(Atoms().nil);
        for (size_t k = items.size(); k-- > 0;) list = MakeCompound(Atoms().dot, {items[k], list});
        return list;
      }
    }
    return MakeAtomCell(Atoms().nil);
  }

  // True if the current token can start a term.
  bool StartsTerm(const Token& t) {
    switch (t.kind) {
      case Tok::kEOF:
      case Tok::kEnd:
        return false;
      case Tok::kPunct:
        return t.text == "(" || t.text == "[" || t.text == "{";
      case Tok::kOpenCT:
        return true;
      default:
        return true;
    }
  }

  bool IsTermEnd(const Token& t) {
    if (t.kind == Tok::kEnd || t.kind == Tok::kEOF) return true;
    if (t.kind == Tok::kPunct)
      return t.text == ")" || t.text == "]" || t.text == "}" || t.text == "," || t.text == "|";
    return false;
  }

  std::vector<Cell> ParseArgs() {
    // Current token is the '(' of the argument list.
    Advance();
    std::vector<Cell> args;
    while (true) {
      args.push_back(Parse(1200, true));
      const Token& t = Cur();
      if (IsPunct(t, ',')) {
        Advance();
        continue;
      }
      if (IsPunct(t, ')')) {
        Advance();
        return args;
      }
      Fail("expected ',' or ')' in the arguments", t);
    }
  }

  // Parses a primary term; *prec gets its priority.
  Cell ParsePrimary(int max, int* prec, bool arg) {
    *prec = 0;
    Token t = Cur();
    switch (t.kind) {
      case Tok::kInt:
        Advance();
        return MakeIntCell(t.ival);
      case Tok::kFloat:
        Advance();
        return MakeFloatCell(t.fval);
      case Tok::kVar:
        Advance();
        return MakeVar(t.text);
      case Tok::kString:
        Advance();
        return MakeText(t.text, r.options_.double_quotes);
      case Tok::kBackQuote:
        Advance();
        return MakeText(t.text, r.options_.back_quotes);
      case Tok::kPunct: {
        if (t.text == "(") {
          Advance();
          Cell inner = Parse(1200);
          if (!IsPunct(Cur(), ')')) Fail("expected ')'", Cur());
          Advance();
          return inner;
        }
        if (t.text == "[") {
          Advance();
          if (IsPunct(Cur(), ']')) {
            Advance();
            return NameTail(Atoms().nil, max, prec, t, arg);
          }
          std::vector<Cell> items;
          Cell tail = MakeAtomCell(Atoms().nil);
          while (true) {
            items.push_back(Parse(1200, true));
            const Token& n = Cur();
            if (IsPunct(n, ',')) {
              Advance();
              continue;
            }
            if (IsPunct(n, '|')) {
              Advance();
              tail = Parse(1200, true);
              if (!IsPunct(Cur(), ']')) Fail("expected ']' after the list tail", Cur());
              Advance();
              break;
            }
            if (IsPunct(n, ']')) {
              Advance();
              break;
            }
            Fail("expected ',', '|' or ']' in a list", n);
          }
          for (size_t k = items.size(); k-- > 0;)
            tail = MakeCompound(Atoms().dot, {items[k], tail});
          return tail;
        }
        if (t.text == "{") {
          Advance();
          if (IsPunct(Cur(), '}')) {
            Advance();
            return NameTail(Atoms().curly, max, prec, t, arg);
          }
          Cell inner = Parse(1200);
          if (!IsPunct(Cur(), '}')) Fail("expected '}'", Cur());
          Advance();
          return MakeCompound(Atoms().curly, {inner});
        }
        if (t.text == ",") Fail("unexpected ','; a term was expected", t);
        if (t.text == "|") Fail("unexpected '|'; a term was expected", t);
        Fail("unexpected '" + t.text + "'; a term was expected", t);
      }
      case Tok::kName:
      case Tok::kQName: {
        Advance();
        AtomId name = Intern(t.text);
        // Negative numeric literal: '-' directly followed by a number.
        if (t.kind == Tok::kName && t.text == "-") {
          const Token& n = Cur();
          if (!n.layout_before && (n.kind == Tok::kInt || n.kind == Tok::kFloat)) {
            Token num = n;
            Advance();
            return num.kind == Tok::kInt ? MakeIntCell(-num.ival) : MakeFloatCell(-num.fval);
          }
        }
        return NameTail(name, max, prec, t, arg);
      }
      case Tok::kEnd:
        Fail("unexpected end of clause; a term was expected", t);
      case Tok::kEOF:
        FailIncomplete("unexpected end of file; a term was expected", t.line, t.col);
      case Tok::kOpenCT:
        break;
    }
    Fail("unexpected token", t);
  }

  // After a name token: functional notation, prefix operator, or plain atom.
  Cell NameTail(AtomId name, int max, int* prec, const Token& name_tok, bool arg) {
    const Token& n = Cur();
    if (IsPunct(n, '(') && !n.layout_before) {
      std::vector<Cell> args = ParseArgs();
      return MakeCompound(name, args);
    }
    if (name_tok.kind == Tok::kName || name_tok.kind == Tok::kQName) {
      OpDef d = r.ops_.Lookup(name);
      if (d.prefix && name_tok.kind == Tok::kName) {
        // A prefix operator applies when a term follows that is not an infix operator.
        const Token& nx = Cur();
        bool operand = StartsTerm(nx) && !IsTermEnd(nx);
        if (operand && (nx.kind == Tok::kName)) {
          OpDef nd = r.ops_.Lookup(Intern(nx.text));
          if ((nd.infix || nd.postfix) && !nd.prefix) {
            // "- = x": the prefix op is an atom operand of the infix op, unless
            // the next name opens an argument list.
            Token save = nx;
            operand = false;
            (void)save;
          }
        }
        if (operand) {
          int p = d.prefix;
          int ap = d.prefix_type == OpType::kFy ? p : p - 1;
          if (p > max) {
            p = 999;
            ap = 999;
          }
          Cell operand_term = Parse(ap, arg);
          *prec = p;
          return MakeCompound(name, {operand_term});
        }
        *prec = std::max(d.prefix, d.infix) > max ? 0 : std::max(d.prefix, d.infix);
        if (*prec > max) *prec = 0;
        return MakeAtomCell(name);
      }
      if (d.any() && name_tok.kind == Tok::kName) {
        int p = std::max(d.infix, d.postfix);
        *prec = p <= max ? p : 0;
      }
    }
    return MakeAtomCell(name);
  }

  // `arg`: an argument or list element, where ',' and '|' separate items
  // but other operators up to 1200 are accepted (as SWI-Prolog does).
  Cell Parse(int max, bool arg = false) {
    if (++depth > 5000) Fail("term too deeply nested (more than 5000 levels)", Cur());
    int left_prec = 0;
    Cell left = ParsePrimary(max, &left_prec, arg);
    while (true) {
      const Token& t = Cur();
      AtomId name;
      if (t.kind == Tok::kName) {
        name = Intern(t.text);
      } else if (IsPunct(t, ',') && !arg) {
        name = Atoms().comma;
      } else if (IsPunct(t, '|') && !arg) {
        name = Atoms().bar;
      } else {
        break;
      }
      OpDef d = r.ops_.Lookup(name);
      if (d.infix) {
        int p = d.infix;
        int lp = d.infix_type == OpType::kYfx ? p : p - 1;
        int rp = d.infix_type == OpType::kXfy ? p : p - 1;
        if (p <= max && left_prec <= lp) {
          Token optok = t;
          Advance();
          // An infix operator followed by nothing that starts a term may be a postfix one.
          Cell right = Parse(rp, arg);
          if (name == Atoms().bar) name = Atoms().semicolon;
          left = MakeCompound(name, {left, right});
          left_prec = p;
          continue;
        }
      }
      if (d.postfix) {
        int p = d.postfix;
        int lp = d.postfix_type == OpType::kYf ? p : p - 1;
        if (p <= max && left_prec <= lp) {
          Advance();
          left = MakeCompound(name, {left});
          left_prec = p;
          continue;
        }
      }
      break;
    }
    --depth;
    return left;
  }

  void SkipToEnd() {
    // Skip tokens until the end token or EOF (lexical errors skip characters).
    while (true) {
      try {
        if (have) {
          if (tok.kind == Tok::kEnd || tok.kind == Tok::kEOF) {
            have = false;
            return;
          }
          have = false;
        }
        Lex(tok);
        if (tok.kind == Tok::kEnd || tok.kind == Tok::kEOF) return;
      } catch (const ParseError&) {
        if (!Eof()) Get();
        have = false;
        if (Eof()) return;
      }
    }
  }

  void Finish() {
    for (const auto& [name, v] : out->var_names) {
      if (var_count[name] == 1 && name[0] != '_') out->singletons.push_back(name);
    }
  }
};

Reader::Reader(std::string_view text, const OpTable& ops, ReadOptions options)
    : text_(text), ops_(ops), options_(options) {}

bool Reader::AtEnd() {
  Store scratch;
  ReadTerm rt;
  Impl impl{*this, scratch, &rt, {}, false, {}, {}, 0};
  size_t p = pos_;
  int l = line_, c = col_;
  try {
    impl.SkipLayout();
  } catch (const ParseError&) {
  }
  bool end = pos_ >= text_.size();
  pos_ = p;
  line_ = l;
  col_ = c;
  return end;
}

int Reader::Next(Store& store, ReadTerm* out, SyntaxError* error) {
  *out = ReadTerm{};
  size_t mark = store.size();
  Impl impl{*this, store, out, {}, false, {}, {}, 0};
  try {
    const Token& first = impl.Cur();
    if (first.kind == Tok::kEOF) return 0;
    out->line = first.line;
    out->column = first.col;
    out->term = impl.Parse(1200);
    const Token& t = impl.Cur();
    if (t.kind != Tok::kEnd) {
      if (t.kind == Tok::kEOF) {
        impl.FailIncomplete("end of file in clause (missing '.' at the end?)", t.line, t.col);
      }
      impl.Fail("operator expected", t);
    }
    impl.Advance();
    impl.Finish();
    return 1;
  } catch (const ParseError& e) {
    error->line = e.line;
    error->column = e.col;
    error->message = e.message;
    error->incomplete = e.incomplete;
    store.resize(mark);
    impl.SkipToEnd();
    return -1;
  }
}

bool Reader::ReadSingle(Store& store, ReadTerm* out, SyntaxError* error) {
  *out = ReadTerm{};
  size_t mark = store.size();
  Impl impl{*this, store, out, {}, false, {}, {}, 0};
  try {
    const Token& first = impl.Cur();
    if (first.kind == Tok::kEOF) impl.Fail("empty text; a term was expected", first);
    out->line = first.line;
    out->column = first.col;
    out->term = impl.Parse(1200);
    const Token& t = impl.Cur();
    if (t.kind == Tok::kEnd) {
      impl.Advance();
      if (impl.Cur().kind != Tok::kEOF) impl.Fail("text after the end of the term", impl.Cur());
    } else if (t.kind != Tok::kEOF) {
      impl.Fail("operator expected", t);
    }
    impl.Finish();
    return true;
  } catch (const ParseError& e) {
    error->line = e.line;
    error->column = e.col;
    error->message = e.message;
    error->incomplete = e.incomplete;
    store.resize(mark);
    return false;
  }
}

}  // namespace somkb::engine::internal
