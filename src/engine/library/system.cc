// SPDX-License-Identifier: BSD-3-Clause
//
// The process-level predicates KnowRob's code calls: setenv/2, unsetenv/1,
// crypt/2 (glibc crypt(3)), process_create/3 and process_wait/2,3
// (posix_spawn, no shell). An isolated query (a served ask) may not change
// the process environment nor start processes: those raise
// permission_error, as program changes do under isolation.
#include <crypt.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/library/library_internal.h"
#include "engine/library/streams.h"
#include "engine/library/text.h"
#include "engine/machine.h"

extern char** environ;

namespace somkb::engine::library {
namespace {

[[noreturn]] void Refuse(CallContext& c, const char* action, const char* type, TermRef culprit) {
  TermRef pi[2] = {c.MakeAtom(internal::Name(c.machine()->current_pred()->name)),
                   c.MakeInt(c.machine()->current_pred()->arity)};
  TermRef formal[3] = {c.MakeAtom(action), c.MakeAtom(type), culprit};
  TermRef ctx[2] = {c.MakeCompound("/", pi),
                    c.MakeAtom("an isolated ask (every served ask) may not change the server's "
                               "process environment or start processes; run it with "
                               "'somkb query' instead")};
  TermRef err[2] = {c.MakeCompound("permission_error", formal), c.MakeCompound("context", ctx)};
  c.Throw(c.MakeCompound("error", err));
}

std::string NeedText(CallContext& c, TermRef t) {
  return TextOrThrow(c, t, "text", kTextAtom | kTextString | kTextNumber | kTextCodes | kTextChars);
}

bool SetEnv(CallContext& c) {
  std::string name = NeedText(c, c.Arg(0));
  std::string value = NeedText(c, c.Arg(1));
  if (c.machine()->options().isolated) Refuse(c, "modify", "environment", c.Arg(0));
  if (name.empty() || name.find('=') != std::string::npos)
    c.ThrowDomainError("environment_variable", c.Arg(0));
  if (::setenv(name.c_str(), value.c_str(), 1) != 0) c.ThrowResourceError("memory");
  return true;
}

bool UnsetEnv(CallContext& c) {
  std::string name = NeedText(c, c.Arg(0));
  if (c.machine()->options().isolated) Refuse(c, "modify", "environment", c.Arg(0));
  if (name.empty() || name.find('=') != std::string::npos)
    c.ThrowDomainError("environment_variable", c.Arg(0));
  ::unsetenv(name.c_str());
  return true;
}

// crypt(+Plain, ?Encrypted): Encrypted (codes) is Plain hashed by crypt(3).
// A proper Encrypted is checked (its hash is the setting); a partial list
// gives its instantiated prefix as the method ("$1$": MD5) with a random
// salt; a variable gets the library's default method and a random salt.
bool Crypt(CallContext& c) {
  std::string plain = NeedText(c, c.Arg(0));
  TermRef enc = c.Arg(1);
  std::string prefix;
  bool partial = enc.IsVar();
  if (!partial) {
    TermRef l = enc;
    for (; l.IsListCell(); l = l.Arg(1)) {
      TermRef e = l.Arg(0);
      if (e.IsVar()) break;
      if (e.IsInt()) {
        prefix.push_back(static_cast<char>(e.IntValue()));
      } else if (e.IsAtom() && e.AtomText().size() == 1) {
        prefix.append(e.AtomText());
      } else {
        c.ThrowTypeError("code", e);
      }
    }
    if (l.IsVar() || (l.IsListCell() && l.Arg(0).IsVar())) {
      partial = true;
    } else if (!l.IsNil()) {
      std::optional<std::string> text = TextOf(c, enc, kTextAtom | kTextString);
      if (!text) c.ThrowTypeError("list", enc);
      prefix = *text;
    }
  }
  std::string setting = prefix;
  if (partial) {
    char salt[CRYPT_GENSALT_OUTPUT_SIZE];
    const char* method = prefix.empty() ? nullptr : prefix.c_str();
    if (crypt_gensalt_rn(method, 0, nullptr, 0, salt, sizeof salt) == nullptr)
      c.ThrowDomainError("crypt_method", c.MakeAtom(prefix));
    setting = salt;
  }
  struct crypt_data data {};
  const char* out = crypt_r(plain.c_str(), setting.c_str(), &data);
  if (out == nullptr || out[0] == '*') {
    if (!partial) return false;
    c.ThrowDomainError("crypt_method", c.MakeAtom(prefix));
  }
  return c.Unify(enc, MakeCodes(c, out));
}

// --- process_create/3 -------------------------------------------------------

struct StdSpec {
  enum Kind { kStd, kNull, kPipe } kind = kStd;
  TermRef stream;
};

StdSpec ParseStdSpec(CallContext& c, TermRef opt) {
  TermRef v = opt.Arg(0);
  if (v.IsVar()) c.ThrowInstantiationError();
  StdSpec s;
  if (v.IsAtom() && v.AtomText() == "std") return s;
  if (v.IsAtom() && v.AtomText() == "null") {
    s.kind = StdSpec::kNull;
    return s;
  }
  if (v.IsCompound() && v.Name() == "pipe" && (v.Arity() == 1 || v.Arity() == 2)) {
    s.kind = StdSpec::kPipe;
    s.stream = v.Arg(0);
    if (!s.stream.IsVar()) {
      TermRef a[1] = {s.stream};
      c.ThrowError(c.MakeCompound("uninstantiation_error", a));
    }
    return s;
  }
  c.ThrowDomainError("process_stream", opt);
}

std::string ExeText(CallContext& c, TermRef exe, bool* search) {
  *search = false;
  if (exe.IsVar()) c.ThrowInstantiationError();
  if (exe.IsCompound() && exe.Arity() == 1 && (exe.Name() == "path" || exe.Name() == "file")) {
    *search = exe.Name() == "path";
    return TextOrThrow(c, exe.Arg(0), "atom", kTextAtom | kTextString);
  }
  std::optional<std::string> t = TextOf(c, exe, kTextAtom | kTextString);
  if (!t) c.ThrowTypeError("callable", exe);
  return *t;
}

bool ProcessCreate(CallContext& c) {
  TermRef exe = c.Arg(0);
  bool search = false;
  std::string path = ExeText(c, exe, &search);
  std::vector<std::string> args = {path};
  for (TermRef a : ProperList(c, c.Arg(1))) {
    if (a.IsCompound() && a.Arity() == 1 && a.Name() == "file") a = a.Arg(0);
    args.push_back(
        TextOrThrow(c, a, "text", kTextAtom | kTextString | kTextNumber | kTextCodes | kTextChars));
  }
  StdSpec io[3];
  std::optional<TermRef> pid_out;
  bool detached = false;
  std::optional<std::string> cwd;
  std::optional<std::vector<std::string>> env;
  for (TermRef o : ProperList(c, c.Arg(2))) {
    if (o.IsVar()) c.ThrowInstantiationError();
    if (!o.IsCompound() || o.Arity() != 1) c.ThrowDomainError("process_option", o);
    std::string_view n = o.Name();
    if (n == "stdin")
      io[0] = ParseStdSpec(c, o);
    else if (n == "stdout")
      io[1] = ParseStdSpec(c, o);
    else if (n == "stderr")
      io[2] = ParseStdSpec(c, o);
    else if (n == "process")
      pid_out = o.Arg(0);
    else if (n == "detached")
      detached = o.Arg(0).IsAtom() && o.Arg(0).AtomText() == "true";
    else if (n == "cwd")
      cwd = TextOrThrow(c, o.Arg(0), "atom", kTextAtom | kTextString);
    else if (n == "env" || n == "environment") {
      std::vector<std::string> e;
      if (n == "environment")
        for (char** p = environ; *p != nullptr; ++p) e.emplace_back(*p);
      for (TermRef kv : ProperList(c, o.Arg(0))) {
        if (!kv.IsCompound() || kv.Name() != "=" || kv.Arity() != 2)
          c.ThrowTypeError("environment_variable", kv);
        e.push_back(NeedText(c, kv.Arg(0)) + "=" + NeedText(c, kv.Arg(1)));
      }
      env = std::move(e);
    } else if (n == "window" || n == "priority" || n == "timeout") {
      // accepted: no meaning for a POSIX child here
    } else {
      c.ThrowDomainError("process_option", o);
    }
  }
  if (c.machine()->options().isolated) Refuse(c, "create", "process", exe);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  if (detached) posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSID);
  int parent_end[3] = {-1, -1, -1};
  int child_end[3] = {-1, -1, -1};
  auto cleanup = [&] {
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    for (int i = 0; i < 3; ++i) {
      if (child_end[i] >= 0) ::close(child_end[i]);
    }
  };
  for (int i = 0; i < 3; ++i) {
    if (io[i].kind == StdSpec::kNull) {
      posix_spawn_file_actions_addopen(&fa, i, "/dev/null", i == 0 ? O_RDONLY : O_WRONLY, 0);
    } else if (io[i].kind == StdSpec::kPipe) {
      int p[2];
      if (pipe2(p, O_CLOEXEC) != 0) {
        cleanup();
        for (int k = 0; k < i; ++k)
          if (parent_end[k] >= 0) ::close(parent_end[k]);
        c.ThrowResourceError("file_descriptors");
      }
      parent_end[i] = i == 0 ? p[1] : p[0];
      child_end[i] = i == 0 ? p[0] : p[1];
      posix_spawn_file_actions_adddup2(&fa, child_end[i], i);
    }
  }
  if (cwd) posix_spawn_file_actions_addchdir_np(&fa, cwd->c_str());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  if (env) {
    for (std::string& e : *env) envp.push_back(e.data());
    envp.push_back(nullptr);
  }
  // What this query printed goes out before the child writes to the same fd.
  c.machine()->Flush();
  std::cout.flush();
  std::cerr.flush();
  pid_t pid = -1;
  int rc =
      search
          ? posix_spawnp(&pid, path.c_str(), &fa, &attr, argv.data(), env ? envp.data() : environ)
          : posix_spawn(&pid, path.c_str(), &fa, &attr, argv.data(), env ? envp.data() : environ);
  cleanup();
  if (rc != 0) {
    for (int i = 0; i < 3; ++i)
      if (parent_end[i] >= 0) ::close(parent_end[i]);
    TermRef a[2] = {c.MakeAtom("source_sink"), exe};
    TermRef pi[2] = {c.MakeAtom("process_create"), c.MakeInt(3)};
    TermRef ctx[2] = {c.MakeCompound("/", pi), c.MakeAtom(std::strerror(rc))};
    TermRef err[2] = {rc == ENOENT ? c.MakeCompound("existence_error", a)
                                   : c.MakeCompound("permission_error",
                                                    std::vector<TermRef>{c.MakeAtom("execute"),
                                                                         c.MakeAtom("file"), exe}),
                      c.MakeCompound("context", ctx)};
    c.Throw(c.MakeCompound("error", err));
  }
  int pipes = 0;
  for (int i = 0; i < 3; ++i) pipes += parent_end[i] >= 0 ? 1 : 0;
  ProcessRecord& rec = AddProcess(c, pid, path, !pid_out.has_value() && !detached);
  rec.open_pipes = pipes;
  for (int i = 0; i < 3; ++i) {
    if (parent_end[i] < 0) continue;
    static const char* const kName[] = {"stdin", "stdout", "stderr"};
    TermRef s = AdoptFd(c, parent_end[i], i != 0, path + " " + kName[i], pid);
    if (!c.Unify(io[i].stream, s)) return false;
  }
  if (pid_out) return c.Unify(*pid_out, c.MakeInt(pid));
  if (pipes == 0 && !detached) {
    ProcessRecord* p = FindProcess(c, pid);
    while (waitpid(pid, &p->status, 0) < 0 && errno == EINTR) {
    }
    p->done = true;
    CheckAutoWaited(c, *p);
  }
  return true;
}

TermRef StatusTerm(CallContext& c, int status) {
  if (WIFEXITED(status)) {
    TermRef a[1] = {c.MakeInt(WEXITSTATUS(status))};
    return c.MakeCompound("exit", a);
  }
  TermRef a[1] = {c.MakeInt(WIFSIGNALED(status) ? WTERMSIG(status) : 0)};
  return c.MakeCompound("killed", a);
}

// process_wait(+Pid, -Status[, +Options]): exit(Code) or killed(Signal);
// timeout(Secs) (0: poll) gives Status = timeout when it is still running.
bool ProcessWait(CallContext& c) {
  TermRef pid_t_ = c.Arg(0);
  if (pid_t_.IsVar()) c.ThrowInstantiationError();
  if (!pid_t_.IsInt()) c.ThrowTypeError("integer", pid_t_);
  double timeout = -1;
  if (c.arity() == 3) {
    for (TermRef o : ProperList(c, c.Arg(2))) {
      if (o.IsCompound() && o.Arity() == 1 && o.Name() == "timeout") {
        TermRef v = o.Arg(0);
        if (v.IsNumber())
          timeout = v.NumberValue();
        else if (!(v.IsAtom() && v.AtomText() == "infinite"))
          c.ThrowDomainError("timeout", v);
      } else if (!(o.IsCompound() && o.Arity() == 1 && o.Name() == "release")) {
        c.ThrowDomainError("process_wait_option", o);
      }
    }
  }
  ProcessRecord* p = FindProcess(c, static_cast<pid_t>(pid_t_.IntValue()));
  if (p == nullptr) c.ThrowExistenceError("process", pid_t_);
  if (!p->done) {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (true) {
      pid_t r = waitpid(p->pid, &p->status, timeout < 0 ? 0 : WNOHANG);
      if (r == p->pid) {
        p->done = true;
        break;
      }
      if (r < 0 && errno != EINTR) c.ThrowExistenceError("process", pid_t_);
      if (timeout >= 0) {
        if (std::chrono::steady_clock::now() >= deadline)
          return c.UnifyArg(1, c.MakeAtom("timeout"));
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      c.machine()->PollLimits();
    }
  }
  return c.UnifyArg(1, StatusTerm(c, p->status));
}

}  // namespace

void RegisterSystemBuiltins(BuiltinRegistry& r) {
  r.AddDet("setenv", 2, SetEnv);
  r.AddDet("unsetenv", 1, UnsetEnv);
  r.AddDet("crypt", 2, Crypt);
  r.AddDet("process_create", 3, ProcessCreate);
  r.AddDet("process_wait", 2, ProcessWait);
  r.AddDet("process_wait", 3, ProcessWait);
}

}  // namespace somkb::engine::library
