// SPDX-License-Identifier: BSD-3-Clause
//
// The query's streams (streams.cc): files from open/3,4, process pipes and
// http_open/3 bodies, named by '$stream'(N) handles or aliases. Each query
// has its own table; its streams are flushed and closed when it ends.
#pragma once

#include <sys/types.h>

#include <string>
#include <string_view>

#include "somkb/engine/builtin.h"

namespace somkb::engine::library {

// Writes text to the output stream `s` (an alias or a '$stream'(N) handle):
// the ISO errors for a variable, an unknown stream or an input stream.
void WriteToStream(CallContext& c, TermRef s, std::string_view text);
// Flushes the output stream `s` (flush_output/1).
void FlushStream(CallContext& c, TermRef s);

// A new stream over an open file descriptor (a process pipe): the table owns
// the fd. `pid` (>0) is a process that close/1 waits for when `wait_on_close`
// (process_create/3 without process(Pid) waits after its last pipe closes).
TermRef AdoptFd(CallContext& c, int fd, bool input, std::string name, pid_t pid);
// A new input stream that reads `data` (an http_open/3 body).
TermRef OpenMemoryInput(CallContext& c, std::string data, std::string name);

// Processes process_create/3 started in this query (system.cc reaps them).
struct ProcessRecord {
  pid_t pid = -1;
  std::string exe;
  bool auto_wait = false;  // no process(Pid): waited for when its last pipe closes
  int open_pipes = 0;
  bool done = false;
  int status = 0;  // waitpid status once done
};
ProcessRecord& AddProcess(CallContext& c, pid_t pid, std::string exe, bool auto_wait);
// The record of `pid` started in this query, or nullptr.
ProcessRecord* FindProcess(CallContext& c, pid_t pid);
// process_error(Exe, exit(Code)|killed(Sig)) for a process that was waited
// for without process(Pid) and did not exit with 0.
void CheckAutoWaited(CallContext& c, const ProcessRecord& p);

// error(permission_error(access, source_sink, Culprit), context(Name/Arity,
// Why)) when the query may not touch files (QueryOptions::file_access).
void RefuseWithoutFileAccess(CallContext& c, const char* name, int arity, TermRef culprit);

}  // namespace somkb::engine::library
