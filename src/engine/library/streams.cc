// SPDX-License-Identifier: BSD-3-Clause
//
// Streams: open/3,4, close/1,2, current_output/1, set_output/1 (and the
// input pair), read_term/3, read/2, read_line_to_codes/2,3,
// read_line_to_string/2, at_end_of_stream/1, flush_output/1 and the
// '$stream_*' helpers of stream_property/2 (streams.pl). A stream is
// '$stream'(N): 0, 1 and 2 are user_input, user_output and user_error; the
// others live in the query's table and are closed when the query ends, so
// no query leaks a descriptor.
#include "engine/library/streams.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/atom_table.h"
#include "engine/library/library_internal.h"
#include "engine/library/text.h"
#include "engine/machine.h"
#include "engine/reader.h"

namespace somkb::engine::library {
namespace {

constexpr int64_t kUserInput = 0;
constexpr int64_t kUserOutput = 1;
constexpr int64_t kUserError = 2;

struct Stream {
  int64_t id = 0;
  bool input = false;
  std::string mode;       // read, write, append, update
  std::string file_name;  // the file, command or URL it reads or writes
  std::string alias;
  bool binary = false;
  std::string encoding = "utf8";
  int fd = -1;       // -1: a memory stream (http_open/3 body)
  pid_t pid = -1;    // a process pipe: its process
  std::string rbuf;  // input read ahead
  size_t rpos = 0;   // next unread byte of rbuf
  bool src_eof = false;
  bool past_eof = false;  // a read returned end of file
  std::string wbuf;       // output not yet written
  bool write_failed = false;
  int write_errno = 0;
};

struct StreamTable {
  std::map<int64_t, std::unique_ptr<Stream>> open;
  std::map<std::string, int64_t> aliases;
  std::vector<ProcessRecord> processes;
  int64_t next_id = 3;
  int64_t cur_out = kUserOutput;
  int64_t cur_in = kUserInput;
  std::unique_ptr<Stream> stdin_stream;  // user_input's read-ahead for this query

  ~StreamTable() {
    for (auto& [id, s] : open) CloseFd(*s);
    // Children that ended are reaped; running ones are left to run (as
    // SWI-Prolog leaves a process nobody waits for).
    for (ProcessRecord& p : processes)
      if (!p.done) waitpid(p.pid, &p.status, WNOHANG);
  }

  static bool FlushFd(Stream& s) {
    size_t off = 0;
    while (off < s.wbuf.size() && s.fd >= 0) {
      ssize_t n = ::write(s.fd, s.wbuf.data() + off, s.wbuf.size() - off);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        s.write_failed = true;
        s.write_errno = errno;
        break;
      }
      off += static_cast<size_t>(n);
    }
    s.wbuf.clear();
    return !s.write_failed;
  }
  static void CloseFd(Stream& s) {
    if (!s.input) FlushFd(s);
    if (s.fd >= 0) ::close(s.fd);
    s.fd = -1;
  }
};

StreamTable& Table(CallContext& c) {
  std::shared_ptr<void>& slot = c.machine()->stream_table();
  if (!slot) slot = std::make_shared<StreamTable>();
  return *static_cast<StreamTable*>(slot.get());
}

[[noreturn]] void ThrowWith(CallContext& c, TermRef formal, std::string_view why) {
  TermRef pi[2] = {c.MakeAtom(internal::Name(c.machine()->current_pred()->name)),
                   c.MakeInt(c.machine()->current_pred()->arity)};
  TermRef ctx[2] = {c.MakeCompound("/", pi), c.MakeAtom(why)};
  TermRef err[2] = {formal, c.MakeCompound("context", ctx)};
  c.Throw(c.MakeCompound("error", err));
}

TermRef Handle(CallContext& c, int64_t id) {
  TermRef a[1] = {c.MakeInt(id)};
  return c.MakeCompound("$stream", a);
}

// The id of stream-or-alias `s`; ISO errors otherwise.
int64_t StreamId(CallContext& c, TermRef s) {
  if (s.IsVar()) c.ThrowInstantiationError();
  StreamTable& t = Table(c);
  if (s.IsAtom()) {
    std::string_view n = s.AtomText();
    if (n == "user_input") return kUserInput;
    if (n == "user_output") return kUserOutput;
    if (n == "user_error") return kUserError;
    if (n == "current_output") return t.cur_out;
    if (n == "current_input") return t.cur_in;
    auto it = t.aliases.find(std::string(n));
    if (it == t.aliases.end()) c.ThrowExistenceError("stream", s);
    return it->second;
  }
  if (s.IsCompound() && s.Name() == "$stream" && s.Arity() == 1 && s.Arg(0).IsInt()) {
    int64_t id = s.Arg(0).IntValue();
    if (id >= 0 && id <= kUserError) return id;
    if (t.open.count(id) == 0) c.ThrowExistenceError("stream", s);
    return id;
  }
  c.ThrowDomainError("stream_or_alias", s);
}

Stream& StdinStream(StreamTable& t) {
  if (!t.stdin_stream) {
    t.stdin_stream = std::make_unique<Stream>();
    t.stdin_stream->input = true;
    t.stdin_stream->fd = 0;
    t.stdin_stream->mode = "read";
  }
  return *t.stdin_stream;
}

// The input stream `s`: permission_error(input, stream, S) for an output one.
Stream& InputStream(CallContext& c, TermRef s) {
  int64_t id = StreamId(c, s);
  StreamTable& t = Table(c);
  if (id == kUserInput) return StdinStream(t);
  if (id == kUserOutput || id == kUserError) c.ThrowPermissionError("input", "stream", s);
  Stream& st = *t.open.at(id);
  if (!st.input) c.ThrowPermissionError("input", "stream", s);
  return st;
}

bool Fill(Stream& s) {
  if (s.fd < 0 || s.src_eof) return false;
  if (s.rpos > (1u << 16) && s.rpos * 2 > s.rbuf.size()) {
    s.rbuf.erase(0, s.rpos);
    s.rpos = 0;
  }
  char buf[1 << 16];
  while (true) {
    ssize_t n = ::read(s.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      s.src_eof = true;
      return false;
    }
    s.rbuf.append(buf, static_cast<size_t>(n));
    return true;
  }
}

// The next line into *line (without its end); false at end of file.
bool ReadLine(CallContext& c, Stream& s, std::string* line, bool* newline) {
  size_t scanned = s.rpos;
  while (true) {
    size_t nl = s.rbuf.find('\n', scanned);
    if (nl != std::string::npos) {
      line->assign(s.rbuf, s.rpos, nl - s.rpos);
      s.rpos = nl + 1;
      *newline = true;
      return true;
    }
    scanned = s.rbuf.size();
    size_t before = s.rpos;
    if (!Fill(s)) break;
    scanned -= before - s.rpos;  // Fill may have moved the unread text to the front
    c.machine()->PollLimits();
  }
  if (s.rpos < s.rbuf.size()) {
    line->assign(s.rbuf, s.rpos, std::string::npos);
    s.rpos = s.rbuf.size();
    *newline = false;
    return true;
  }
  s.past_eof = true;
  return false;
}

bool AtEnd(Stream& s) {
  if (s.rpos < s.rbuf.size()) return false;
  return !Fill(s);
}

void WriteBytes(Stream& s, std::string_view text) {
  s.wbuf.append(text);
  if (s.wbuf.size() > (1u << 16)) StreamTable::FlushFd(s);
}

void WriteId(CallContext& c, int64_t id, TermRef culprit, std::string_view text) {
  internal::Machine& m = *c.machine();
  if (id == kUserOutput) {
    m.WriteUser(text);
    return;
  }
  if (id == kUserError) {
    m.Flush();
    std::cerr << text << std::flush;
    return;
  }
  if (id == kUserInput) c.ThrowPermissionError("output", "stream", culprit);
  Stream& s = *Table(c).open.at(id);
  if (s.input) c.ThrowPermissionError("output", "stream", culprit);
  WriteBytes(s, text);
}

std::string ErrnoText(int e) { return std::strerror(e); }

// --- open/close -------------------------------------------------------------

struct OpenOptions {
  std::string alias;
  bool binary = false;
  std::string encoding = "utf8";
};

OpenOptions ParseOpenOptions(CallContext& c, TermRef list) {
  OpenOptions o;
  for (TermRef e : ProperList(c, list)) {
    if (e.IsVar()) c.ThrowInstantiationError();
    if (!e.IsCompound() || e.Arity() != 1) c.ThrowDomainError("stream_option", e);
    std::string_view n = e.Name();
    TermRef v = e.Arg(0);
    if (n == "alias") {
      if (v.IsVar()) c.ThrowInstantiationError();
      if (!v.IsAtom()) c.ThrowTypeError("atom", v);
      o.alias = std::string(v.AtomText());
    } else if (n == "type") {
      if (v.IsVar()) c.ThrowInstantiationError();
      if (!v.IsAtom() || (v.AtomText() != "text" && v.AtomText() != "binary"))
        c.ThrowDomainError("stream_option", e);
      o.binary = v.AtomText() == "binary";
    } else if (n == "encoding") {
      if (v.IsVar()) c.ThrowInstantiationError();
      if (!v.IsAtom()) c.ThrowDomainError("stream_option", e);
      o.encoding = std::string(v.AtomText());
    } else if (n == "eof_action" || n == "create" || n == "lock" || n == "wait" || n == "bom" ||
               n == "buffer" || n == "close_on_abort" || n == "newline" || n == "locale" ||
               n == "reposition") {
      // accepted: no effect on a plain POSIX file here
    } else {
      c.ThrowDomainError("stream_option", e);
    }
  }
  return o;
}

int64_t AddStream(CallContext& c, std::unique_ptr<Stream> s) {
  StreamTable& t = Table(c);
  int64_t id = t.next_id++;
  s->id = id;
  if (!s->alias.empty()) t.aliases[s->alias] = id;
  t.open[id] = std::move(s);
  return id;
}

bool Open(CallContext& c, bool with_options) {
  TermRef file = c.Arg(0), mode = c.Arg(1), out = c.Arg(2);
  if (file.IsVar() || mode.IsVar()) c.ThrowInstantiationError();
  if (!mode.IsAtom()) c.ThrowTypeError("atom", mode);
  std::string_view m = mode.AtomText();
  if (m != "read" && m != "write" && m != "append" && m != "update")
    c.ThrowDomainError("io_mode", mode);
  if (!out.IsVar()) {
    TermRef a[1] = {out};
    c.ThrowError(c.MakeCompound("uninstantiation_error", a));
  }
  std::optional<std::string> path = TextOf(c, file, kTextAtom | kTextString);
  if (!path || path->empty()) c.ThrowDomainError("source_sink", file);
  OpenOptions o = with_options ? ParseOpenOptions(c, c.Arg(3)) : OpenOptions{};
  StreamTable& t = Table(c);
  if (!o.alias.empty() && (t.aliases.count(o.alias) != 0 || o.alias == "user_input" ||
                           o.alias == "user_output" || o.alias == "user_error")) {
    TermRef a[1] = {c.MakeAtom(o.alias)};
    c.ThrowPermissionError("open", "source_sink", c.MakeCompound("alias", a));
  }
  RefuseWithoutFileAccess(c, "open", with_options ? 4 : 3, file);
  int flags = O_CLOEXEC;
  if (m == "read")
    flags |= O_RDONLY;
  else if (m == "write")
    flags |= O_WRONLY | O_CREAT | O_TRUNC;
  else if (m == "append")
    flags |= O_WRONLY | O_CREAT | O_APPEND;
  else
    flags |= O_WRONLY | O_CREAT;
  int fd = ::open(path->c_str(), flags, 0666);
  if (fd < 0) {
    int e = errno;
    TermRef a[2] = {c.MakeAtom("source_sink"), file};
    if (e == ENOENT || e == ENOTDIR)
      ThrowWith(c, c.MakeCompound("existence_error", a), ErrnoText(e));
    TermRef p[3] = {c.MakeAtom("open"), c.MakeAtom("source_sink"), file};
    ThrowWith(c, c.MakeCompound("permission_error", p), ErrnoText(e));
  }
  struct stat sb {};
  if (fstat(fd, &sb) == 0 && S_ISDIR(sb.st_mode)) {
    ::close(fd);
    TermRef p[3] = {c.MakeAtom("open"), c.MakeAtom("source_sink"), file};
    ThrowWith(c, c.MakeCompound("permission_error", p), ErrnoText(EISDIR));
  }
  auto s = std::make_unique<Stream>();
  s->input = m == "read";
  s->mode = std::string(m);
  char resolved[PATH_MAX];
  s->file_name = realpath(path->c_str(), resolved) != nullptr ? resolved : *path;
  s->alias = o.alias;
  s->binary = o.binary;
  s->encoding = o.encoding;
  s->fd = fd;
  int64_t id = AddStream(c, std::move(s));
  return c.Unify(out, Handle(c, id));
}

void ResetCurrent(CallContext& c, StreamTable& t, int64_t id) {
  if (t.cur_out == id) {
    t.cur_out = kUserOutput;
    c.machine()->set_output_redirect(nullptr);
  }
  if (t.cur_in == id) t.cur_in = kUserInput;
}

bool Close(CallContext& c) {
  TermRef s = c.Arg(0);
  if (c.arity() == 2) ProperList(c, c.Arg(1));  // force(Bool): nothing is left half-closed here
  int64_t id = StreamId(c, s);
  if (id <= kUserError) return true;  // closing a standard stream does nothing (SWI-Prolog)
  StreamTable& t = Table(c);
  std::unique_ptr<Stream> st = std::move(t.open.at(id));
  t.open.erase(id);
  if (!st->alias.empty()) t.aliases.erase(st->alias);
  ResetCurrent(c, t, id);
  StreamTable::CloseFd(*st);
  if (st->pid > 0) {
    ProcessRecord* p = FindProcess(c, st->pid);
    if (p != nullptr && --p->open_pipes == 0 && p->auto_wait && !p->done) {
      while (waitpid(p->pid, &p->status, 0) < 0 && errno == EINTR) {
      }
      p->done = true;
      CheckAutoWaited(c, *p);
    }
  }
  if (st->write_failed) {
    TermRef a[2] = {c.MakeAtom("write"), s};
    ThrowWith(c, c.MakeCompound("io_error", a), ErrnoText(st->write_errno));
  }
  return true;
}

// --- current/set ------------------------------------------------------------

bool CurrentStream(CallContext& c, bool output) {
  TermRef s = c.Arg(0);
  StreamTable& t = Table(c);
  if (!s.IsVar() && !(s.IsCompound() && s.Name() == "$stream" && s.Arity() == 1))
    c.ThrowDomainError("stream", s);
  return c.Unify(s, Handle(c, output ? t.cur_out : t.cur_in));
}

bool SetOutput(CallContext& c) {
  TermRef s = c.Arg(0);
  int64_t id = StreamId(c, s);
  StreamTable& t = Table(c);
  if (id == kUserInput || (id > kUserError && t.open.at(id)->input))
    c.ThrowPermissionError("output", "stream", s);
  t.cur_out = id;
  internal::Machine* m = c.machine();
  if (id == kUserOutput) {
    m->set_output_redirect(nullptr);
  } else if (id == kUserError) {
    m->set_output_redirect([m](std::string_view text) {
      m->Flush();
      std::cerr << text << std::flush;
    });
  } else {
    Stream* st = t.open.at(id).get();
    m->set_output_redirect([st](std::string_view text) { WriteBytes(*st, text); });
  }
  return true;
}

bool SetInput(CallContext& c) {
  TermRef s = c.Arg(0);
  InputStream(c, s);
  Table(c).cur_in = StreamId(c, s);
  return true;
}

// --- reading ----------------------------------------------------------------

bool ReadTerm(CallContext& c, TermRef stream, TermRef term, TermRef options) {
  using namespace internal;
  Machine& m = *c.machine();
  std::vector<TermRef> opts = ProperList(c, options);
  for (TermRef o : opts) {
    if (o.IsVar()) c.ThrowInstantiationError();
    if (!o.IsCompound() || o.Arity() != 1) c.ThrowDomainError("read_option", o);
    std::string_view n = o.Name();
    if (n != "variable_names" && n != "variables" && n != "singletons" && n != "syntax_errors" &&
        n != "double_quotes" && n != "module" && n != "term_position" && n != "backquoted_string" &&
        n != "comments" && n != "subterm_positions")
      c.ThrowDomainError("read_option", o);
  }
  Stream& s = InputStream(c, stream);
  while (true) {
    std::string_view text(s.rbuf.data() + s.rpos, s.rbuf.size() - s.rpos);
    Reader r(text, m.program()->ops(), m.read_options());
    internal::ReadTerm rt;
    SyntaxError err;
    int res = r.Next(m.heap(), &rt, &err);
    // A term cut off by the end of what was read, or a '.' that more text
    // may continue ("a.b"): read on before deciding.
    bool at_buffer_end = res > 0 && r.consumed() >= text.size();
    if ((res == 0 || (res < 0 && err.incomplete) || at_buffer_end) && Fill(s)) {
      m.PollLimits();
      continue;
    }
    if (res == 0) {
      s.rpos = s.rbuf.size();
      s.past_eof = true;
      return c.Unify(term, c.MakeAtom("end_of_file"));
    }
    s.rpos += r.consumed();
    if (res < 0) c.ThrowSyntaxError(err.message);
    std::vector<TermRef> pairs, vars, singles;
    for (const auto& [name, v] : rt.var_names) {
      TermRef nv[2] = {c.MakeAtom(name), TermRef(&m.heap(), v)};
      pairs.push_back(c.MakeCompound("=", nv));
      vars.push_back(TermRef(&m.heap(), v));
      for (const std::string& sn : rt.singletons)
        if (sn == name) singles.push_back(pairs.back());
    }
    if (!c.Unify(term, TermRef(&m.heap(), rt.term))) return false;
    for (TermRef o : opts) {
      std::string_view n = o.Name();
      if (n == "variable_names" && !c.Unify(o.Arg(0), c.MakeList(pairs))) return false;
      if (n == "variables" && !c.Unify(o.Arg(0), c.MakeList(vars))) return false;
      if (n == "singletons" && !c.Unify(o.Arg(0), c.MakeList(singles))) return false;
    }
    return true;
  }
}

bool ReadLineToCodes2(CallContext& c) {
  Stream& s = InputStream(c, c.Arg(0));
  std::string line;
  bool nl = false;
  if (!ReadLine(c, s, &line, &nl)) return c.UnifyArg(1, c.MakeAtom("end_of_file"));
  if (nl && !line.empty() && line.back() == '\r') line.pop_back();
  return c.UnifyArg(1, MakeCodes(c, line));
}

// read_line_to_codes(+S, -Line, ?Tail): the line with its newline, as the
// difference list Line-Tail; a line cut by the end of file (or none) has
// Tail = [] (SWI-Prolog 9 gives [99,100]-[] for a last line "cd").
bool ReadLineToCodes3(CallContext& c) {
  Stream& s = InputStream(c, c.Arg(0));
  std::string line;
  bool nl = false;
  if (!ReadLine(c, s, &line, &nl)) line.clear();
  if (nl) line.push_back('\n');
  std::vector<TermRef> items;
  TermRef codes = MakeCodes(c, line);
  for (TermRef l = codes; l.IsListCell(); l = l.Arg(1)) items.push_back(l.Arg(0));
  if (!c.UnifyArg(1, c.MakeList(items, c.Arg(2)))) return false;
  return nl || c.UnifyArg(2, c.MakeNil());
}

bool ReadLineToString(CallContext& c) {
  Stream& s = InputStream(c, c.Arg(0));
  std::string line;
  bool nl = false;
  if (!ReadLine(c, s, &line, &nl)) return c.UnifyArg(1, c.MakeAtom("end_of_file"));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return c.UnifyArg(1, c.MakeString(line));
}

// --- stream_property/2 helpers ----------------------------------------------

TermRef Prop(CallContext& c, const char* name, TermRef v) {
  TermRef a[1] = {v};
  return c.MakeCompound(name, a);
}

bool StreamProps(CallContext& c) {
  int64_t id = StreamId(c, c.Arg(0));
  StreamTable& t = Table(c);
  std::vector<TermRef> ps;
  if (id <= kUserError) {
    static const char* const kAlias[] = {"user_input", "user_output", "user_error"};
    ps.push_back(Prop(c, "alias", c.MakeAtom(kAlias[id])));
    ps.push_back(Prop(c, "mode", c.MakeAtom(id == kUserInput ? "read" : "append")));
    ps.push_back(c.MakeAtom(id == kUserInput ? "input" : "output"));
    ps.push_back(Prop(c, "file_no", c.MakeInt(id)));
    if (id == kUserInput) ps.push_back(Prop(c, "end_of_stream", c.MakeAtom("not")));
    ps.push_back(Prop(c, "type", c.MakeAtom("text")));
    ps.push_back(Prop(c, "encoding", c.MakeAtom("utf8")));
    ps.push_back(Prop(c, "eof_action", c.MakeAtom("reset")));
    ps.push_back(Prop(c, "reposition", c.MakeAtom("false")));
    return c.UnifyArg(1, c.MakeList(ps));
  }
  Stream& s = *t.open.at(id);
  if (!s.file_name.empty()) ps.push_back(Prop(c, "file_name", c.MakeAtom(s.file_name)));
  ps.push_back(Prop(c, "mode", c.MakeAtom(s.mode)));
  ps.push_back(c.MakeAtom(s.input ? "input" : "output"));
  if (!s.alias.empty()) ps.push_back(Prop(c, "alias", c.MakeAtom(s.alias)));
  if (s.fd >= 0) ps.push_back(Prop(c, "file_no", c.MakeInt(s.fd)));
  if (s.input) {
    const char* eos = s.past_eof ? "past" : (s.rpos < s.rbuf.size() || !s.src_eof) ? "not" : "at";
    ps.push_back(Prop(c, "end_of_stream", c.MakeAtom(eos)));
  }
  ps.push_back(Prop(c, "type", c.MakeAtom(s.binary ? "binary" : "text")));
  ps.push_back(Prop(c, "encoding", c.MakeAtom(s.binary ? "octet" : s.encoding)));
  ps.push_back(Prop(c, "eof_action", c.MakeAtom("eof_code")));
  ps.push_back(Prop(c, "reposition", c.MakeAtom("false")));
  return c.UnifyArg(1, c.MakeList(ps));
}

bool StreamHandles(CallContext& c) {
  StreamTable& t = Table(c);
  std::vector<TermRef> hs = {Handle(c, kUserInput), Handle(c, kUserOutput), Handle(c, kUserError)};
  for (const auto& [id, s] : t.open) hs.push_back(Handle(c, id));
  return c.UnifyArg(0, c.MakeList(hs));
}

}  // namespace

void WriteToStream(CallContext& c, TermRef s, std::string_view text) {
  WriteId(c, StreamId(c, s), s, text);
}

void FlushStream(CallContext& c, TermRef s) {
  int64_t id = StreamId(c, s);
  if (id == kUserOutput) c.machine()->Flush();
  if (id <= kUserError) return;
  Stream& st = *Table(c).open.at(id);
  if (st.input) c.ThrowPermissionError("output", "stream", s);
  if (!StreamTable::FlushFd(st)) {
    TermRef a[2] = {c.MakeAtom("write"), s};
    ThrowWith(c, c.MakeCompound("io_error", a), ErrnoText(st.write_errno));
  }
}

TermRef AdoptFd(CallContext& c, int fd, bool input, std::string name, pid_t pid) {
  auto s = std::make_unique<Stream>();
  s->input = input;
  s->mode = input ? "read" : "write";
  s->file_name = std::move(name);
  s->fd = fd;
  s->pid = pid;
  return Handle(c, AddStream(c, std::move(s)));
}

TermRef OpenMemoryInput(CallContext& c, std::string data, std::string name) {
  auto s = std::make_unique<Stream>();
  s->input = true;
  s->mode = "read";
  s->file_name = std::move(name);
  s->rbuf = std::move(data);
  s->src_eof = true;
  return Handle(c, AddStream(c, std::move(s)));
}

ProcessRecord& AddProcess(CallContext& c, pid_t pid, std::string exe, bool auto_wait) {
  StreamTable& t = Table(c);
  ProcessRecord p;
  p.pid = pid;
  p.exe = std::move(exe);
  p.auto_wait = auto_wait;
  t.processes.push_back(std::move(p));
  return t.processes.back();
}

ProcessRecord* FindProcess(CallContext& c, pid_t pid) {
  for (ProcessRecord& p : Table(c).processes)
    if (p.pid == pid) return &p;
  return nullptr;
}

void CheckAutoWaited(CallContext& c, const ProcessRecord& p) {
  TermRef how;
  if (WIFEXITED(p.status)) {
    if (WEXITSTATUS(p.status) == 0) return;
    TermRef a[1] = {c.MakeInt(WEXITSTATUS(p.status))};
    how = c.MakeCompound("exit", a);
  } else {
    TermRef a[1] = {c.MakeInt(WTERMSIG(p.status))};
    how = c.MakeCompound("killed", a);
  }
  TermRef a[2] = {c.MakeAtom(p.exe), how};
  c.ThrowError(c.MakeCompound("process_error", a));
}

void RefuseWithoutFileAccess(CallContext& c, const char* name, int arity, TermRef culprit) {
  if (c.machine()->options().file_access) return;
  TermRef pi[2] = {c.MakeAtom(name), c.MakeInt(arity)};
  TermRef formal[3] = {c.MakeAtom("access"), c.MakeAtom("source_sink"), culprit};
  TermRef ctx[2] = {c.MakeCompound("/", pi),
                    c.MakeAtom("this server does not let asks read or write files; start it "
                               "with 'somkb serve --allow-file-access' to allow it")};
  TermRef err[2] = {c.MakeCompound("permission_error", formal), c.MakeCompound("context", ctx)};
  c.Throw(c.MakeCompound("error", err));
}

void RegisterStreamBuiltins(BuiltinRegistry& r) {
  r.AddDet("open", 3, [](CallContext& c) { return Open(c, false); });
  r.AddDet("open", 4, [](CallContext& c) { return Open(c, true); });
  r.AddDet("close", 1, Close);
  r.AddDet("close", 2, Close);
  r.AddDet("current_output", 1, [](CallContext& c) { return CurrentStream(c, true); });
  r.AddDet("current_input", 1, [](CallContext& c) { return CurrentStream(c, false); });
  r.AddDet("set_output", 1, SetOutput);
  r.AddDet("set_input", 1, SetInput);
  r.AddDet("read_term", 3,
           [](CallContext& c) { return ReadTerm(c, c.Arg(0), c.Arg(1), c.Arg(2)); });
  r.AddDet("read", 2, [](CallContext& c) { return ReadTerm(c, c.Arg(0), c.Arg(1), c.MakeNil()); });
  r.AddDet("read_line_to_codes", 2, ReadLineToCodes2);
  r.AddDet("read_line_to_codes", 3, ReadLineToCodes3);
  r.AddDet("read_line_to_string", 2, ReadLineToString);
  r.AddDet("at_end_of_stream", 1, [](CallContext& c) { return AtEnd(InputStream(c, c.Arg(0))); });
  r.AddDet("$stream_handles", 1, StreamHandles);
  r.AddDet("$stream_props", 2, StreamProps);
  r.AddDet("$stream_check", 2,
           [](CallContext& c) { return c.UnifyArg(1, Handle(c, StreamId(c, c.Arg(0)))); });
}

}  // namespace somkb::engine::library
