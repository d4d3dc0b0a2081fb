// SPDX-License-Identifier: BSD-3-Clause
//
// Output (write/print/nl & co on the current output or a stream), output capture
// for with_output_to/2, and read_term/2 from standard input.
#include <iostream>
#include <mutex>
#include <string>

#include "engine/arith.h"
#include "engine/builtins_util.h"
#include "engine/library/streams.h"
#include "engine/reader.h"
#include "engine/writer.h"

namespace somkb::engine::internal {
namespace {

// --- output ------------------------------------------------------------------------

void Emit(Ctx& c, std::string_view text) { M(c).Write(text); }

// write/2 & co to their stream argument i: an alias or a '$stream'(N) handle
// (library/streams.cc raises the ISO errors for anything else).
void EmitTo(Ctx& c, uint32_t i, std::string_view text) {
  library::WriteToStream(c, c.Arg(i), text);
}

WriteOptions ParseWriteOptions(Ctx& c, Cell opts) {
  Machine& m = M(c);
  WriteOptions o;
  o.quoted = false;
  o.number_vars = false;
  std::vector<Cell> list;
  Cell tail;
  if (!ListToVector(m, opts, list, &tail)) {
    if (tail.tag == kRef) InstErr(c);
    TypeErr(c, "list", opts);
  }
  for (Cell e : list) {
    e = m.Deref(e);
    if (e.tag == kRef) InstErr(c);
    if (e.tag != kStr || m.heap()[e.value].aux != 1) DomainErr(c, "write_option", e);
    std::string_view n = Name(AtomOf(m.heap()[e.value]));
    Cell v = m.Deref(m.heap()[e.value + 1]);
    if (v.tag == kRef) InstErr(c);
    auto flag = [&]() {
      if (v.tag != kAtom || (Name(AtomOf(v)) != "true" && Name(AtomOf(v)) != "false"))
        DomainErr(c, "write_option", e);
      return Name(AtomOf(v)) == "true";
    };
    if (n == "quoted")
      o.quoted = flag();
    else if (n == "ignore_ops")
      o.ignore_ops = flag();
    else if (n == "numbervars")
      o.number_vars = flag();
    else if (n == "portray" || n == "portrayed")
      flag();
    else if (n == "brace_terms")
      o.brace_terms = flag();
    else if (n == "max_depth") {
      if (v.tag != kInt) DomainErr(c, "write_option", e);
      o.max_depth = static_cast<int>(IntOf(v));
    } else if (n == "character_escapes" || n == "fullstop" || n == "nl" || n == "spacing" ||
               n == "attributes" || n == "cycles" || n == "dotlists" || n == "partial" ||
               n == "variable_names" || n == "priority") {
      // accepted, not needed here
    } else {
      DomainErr(c, "write_option", e);
    }
  }
  return o;
}

WriteOptions Quoted(bool q) {
  WriteOptions o;
  o.quoted = q;
  o.number_vars = true;
  return o;
}

// --- read_term ---------------------------------------------------------------------

bool ReadTermFromStdin(Ctx& c, Cell term_arg, Cell opts) {
  Machine& m = M(c);
  static std::mutex stdin_mu;
  std::lock_guard<std::mutex> lock(stdin_mu);
  static std::string pending;  // text read past the last term
  std::string text = pending;
  while (true) {
    // Try to read one term from what we have.
    Reader r(text, m.program()->ops(), m.read_options());
    Store scratch;
    ReadTerm rt;
    SyntaxError err;
    bool at_end = r.AtEnd();
    if (!at_end) {
      // Find the end of the first clause by reading it.
      Reader r2(text, m.program()->ops(), m.read_options());
      int res = r2.Next(m.heap(), &rt, &err);
      bool need_more = res < 0 && err.incomplete;
      if (!need_more || std::cin.eof()) {
        if (res < 0) {
          pending.clear();
          m.ThrowError(m.NewCompound(Atoms().syntax_error, {AtomC(err.message)}), m.NewVar());
        }
        if (res > 0) {
          // Keep what follows this term.
          pending = text.substr(r2.consumed());
          Cell vn = MakeAtomCell(Atoms().nil);
          std::vector<Cell> pairs, vars;
          for (const auto& [name, v] : rt.var_names) {
            pairs.push_back(m.NewCompound(Atoms().equals, {AtomC(name), v}));
            vars.push_back(v);
          }
          std::vector<Cell> list;
          Cell tail;
          ListToVector(m, opts, list, &tail);
          for (Cell o : list) {
            o = m.Deref(o);
            if (o.tag != kStr || m.heap()[o.value].aux != 1) continue;
            std::string_view n = Name(AtomOf(m.heap()[o.value]));
            if (n == "variable_names" && !m.Unify(m.heap()[o.value + 1], m.NewList(pairs, vn)))
              return false;
            if (n == "variables" && !m.Unify(m.heap()[o.value + 1], m.NewList(vars, vn)))
              return false;
          }
          return m.Unify(term_arg, rt.term);
        }
      }
    } else if (std::cin.eof()) {
      pending.clear();
      return m.Unify(term_arg, MakeAtomCell(Atoms().end_of_file));
    }
    std::string line;
    if (!std::getline(std::cin, line)) {
      if (r.AtEnd()) {
        pending.clear();
        return m.Unify(term_arg, MakeAtomCell(Atoms().end_of_file));
      }
      text += "\n";
      continue;
    }
    text += line;
    text += "\n";
  }
}

// with_output_to/2's sink: string(S), atom(A), codes(Cs), chars(Cs).
bool CaptureResult(Ctx& c) {
  Machine& m = M(c);
  Cell sink = ArgCell(c, 0);
  std::string text = StringText(m.heap(), ArgCell(c, 1));
  if (sink.tag == kRef) InstErr(c);
  if (sink.tag == kStr && m.heap()[sink.value].aux == 1) {
    std::string_view kind = Name(AtomOf(m.heap()[sink.value]));
    Cell out = m.heap()[sink.value + 1];
    if (kind == "string") return m.Unify(out, PushString(m.heap(), text));
    if (kind == "atom") return m.Unify(out, AtomC(text));
    if (kind == "codes" || kind == "chars") {
      std::vector<Cell> items;
      for (size_t i = 0; i < text.size();) {
        size_t start = i;
        unsigned char ch = static_cast<unsigned char>(text[i]);
        int len = ch < 0x80 ? 1 : ch >= 0xF0 ? 4 : ch >= 0xE0 ? 3 : 2;
        uint32_t cp = len == 1 ? ch : ch & (0x3F >> (len - 1));
        for (int k = 1; k < len && i + k < text.size(); ++k)
          cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3F);
        i += static_cast<size_t>(len);
        items.push_back(kind == "codes" ? MakeIntCell(cp) : AtomC(text.substr(start, i - start)));
      }
      return m.Unify(out, m.NewList(items, MakeAtomCell(Atoms().nil)));
    }
  }
  DomainErr(c, "output_sink", sink);
}

}  // namespace

namespace {

// write/1,2 and its relatives, nl, tab, put_char, flush_output.
void RegisterWriters(FamilyTable& t) {
  auto writer = [&](const char* name, WriteOptions o, bool newline) {
    t.det(name, 1, [o, newline](Ctx& c) {
      std::string s = M(c).TermText(M(c).args()[0], o);
      if (newline) s.push_back('\n');
      Emit(c, s);
      return true;
    });
    t.det(name, 2, [o, newline](Ctx& c) {
      std::string s = M(c).TermText(M(c).args()[1], o);
      if (newline) s.push_back('\n');
      EmitTo(c, 0, s);
      return true;
    });
  };
  WriteOptions plain = Quoted(false);
  WriteOptions quoted = Quoted(true);
  WriteOptions canonical;
  canonical.quoted = true;
  canonical.ignore_ops = true;
  canonical.number_vars = false;
  writer("write", plain, false);
  writer("print", quoted, false);
  writer("writeln", plain, true);
  writer("writeq", quoted, false);
  writer("write_canonical", canonical, false);
  t.det("write_term", 2, [](Ctx& c) {
    WriteOptions o = ParseWriteOptions(c, M(c).args()[1]);
    Emit(c, M(c).TermText(M(c).args()[0], o));
    return true;
  });
  t.det("write_term", 3, [](Ctx& c) {
    WriteOptions o = ParseWriteOptions(c, M(c).args()[2]);
    EmitTo(c, 0, M(c).TermText(M(c).args()[1], o));
    return true;
  });
  t.det("nl", 0, [](Ctx& c) {
    Emit(c, "\n");
    return true;
  });
  t.det("nl", 1, [](Ctx& c) {
    EmitTo(c, 0, "\n");
    return true;
  });
  t.det("tab", 1, [](Ctx& c) {
    Num n = Eval(M(c), M(c).args()[0]);
    if (!n.is_int) TypeErr(c, "integer", NumCell(n));
    M(c).Charge(static_cast<size_t>(n.i < 0 ? 0 : n.i));
    Emit(c, std::string(static_cast<size_t>(n.i < 0 ? 0 : n.i), ' '));
    return true;
  });
  t.det("tab", 2, [](Ctx& c) {
    Num n = Eval(M(c), M(c).args()[1]);
    if (!n.is_int) TypeErr(c, "integer", NumCell(n));
    M(c).Charge(static_cast<size_t>(n.i < 0 ? 0 : n.i));
    EmitTo(c, 0, std::string(static_cast<size_t>(n.i < 0 ? 0 : n.i), ' '));
    return true;
  });
  t.det("put_char", 1, [](Ctx& c) {
    Cell a = ArgCell(c, 0);
    if (a.tag == kRef) InstErr(c);
    if (a.tag != kAtom) TypeErr(c, "character", a);
    Emit(c, Name(AtomOf(a)));
    return true;
  });
  t.det("flush_output", 0, [](Ctx& c) {
    M(c).Flush();
    return true;
  });
  t.det("flush_output", 1, [](Ctx& c) {
    library::FlushStream(c, c.Arg(0));
    return true;
  });
}

// with_output_to/2's capture, read_term/2 and read/1.
void RegisterCaptureAndRead(FamilyTable& t) {
  t.det("$begin_capture", 0, [](Ctx& c) {
    c.BeginCapture();
    return true;
  });
  t.det("$end_capture", 1, [](Ctx& c) {
    std::string s = c.EndCapture();
    return UnifyArg(c, 0, PushString(M(c).heap(), s));
  });
  t.det("$capture_result", 2, CaptureResult);
  t.det("read_term", 2,
        [](Ctx& c) { return ReadTermFromStdin(c, M(c).args()[0], M(c).args()[1]); });
  t.det("read", 1,
        [](Ctx& c) { return ReadTermFromStdin(c, M(c).args()[0], MakeAtomCell(Atoms().nil)); });
}

}  // namespace

void RegisterIoBuiltins(BuiltinRegistry& r) {
  FamilyTable t{r};
  RegisterWriters(t);
  RegisterCaptureAndRead(t);
}

}  // namespace somkb::engine::internal
