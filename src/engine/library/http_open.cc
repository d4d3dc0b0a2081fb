// SPDX-License-Identifier: BSD-3-Clause
//
// http_open(+URL, -Stream, +Options): GET an http:// URL (cpp-httplib's
// client) and read its body from Stream. Only where the query may open files
// (QueryOptions::file_access); https:// is refused with a domain error that
// says so (this build has no TLS client).
#include <httplib.h>

#include <optional>
#include <string>

#include "engine/library/library_internal.h"
#include "engine/library/streams.h"
#include "engine/library/text.h"
#include "engine/machine.h"

namespace somkb::engine::library {
namespace {

[[noreturn]] void Fail(CallContext& c, TermRef formal, const std::string& why) {
  TermRef pi[2] = {c.MakeAtom("http_open"), c.MakeInt(3)};
  TermRef ctx[2] = {c.MakeCompound("/", pi), c.MakeAtom(why)};
  TermRef err[2] = {formal, c.MakeCompound("context", ctx)};
  c.Throw(c.MakeCompound("error", err));
}

bool HttpOpen(CallContext& c) {
  TermRef url_t = c.Arg(0);
  if (url_t.IsVar()) c.ThrowInstantiationError();
  std::optional<std::string> url = TextOf(c, url_t, kTextAtom | kTextString);
  if (!url) c.ThrowTypeError("atom", url_t);
  if (!c.Arg(1).IsVar()) {
    TermRef a[1] = {c.Arg(1)};
    c.ThrowError(c.MakeCompound("uninstantiation_error", a));
  }
  std::optional<TermRef> status_out, size_out, final_url;
  double timeout = 30;
  httplib::Headers headers;
  for (TermRef o : ProperList(c, c.Arg(2))) {
    if (o.IsVar()) c.ThrowInstantiationError();
    if (!o.IsCompound()) c.ThrowDomainError("http_option", o);
    std::string_view n = o.Name();
    if (n == "status_code" && o.Arity() == 1) {
      status_out = o.Arg(0);
    } else if (n == "size" && o.Arity() == 1) {
      size_out = o.Arg(0);
    } else if (n == "final_url" && o.Arity() == 1) {
      final_url = o.Arg(0);
    } else if (n == "timeout" && o.Arity() == 1 && o.Arg(0).IsNumber()) {
      timeout = o.Arg(0).NumberValue();
    } else if (n == "method" && o.Arity() == 1) {
      if (!o.Arg(0).IsAtom() || o.Arg(0).AtomText() != "get") c.ThrowDomainError("http_method", o);
    } else if (n == "request_header" && o.Arity() == 1 && o.Arg(0).IsCompound() &&
               o.Arg(0).Name() == "=" && o.Arg(0).Arity() == 2) {
      headers.emplace(TextOrThrow(c, o.Arg(0).Arg(0), "atom"),
                      TextOrThrow(c, o.Arg(0).Arg(1), "atom"));
    } else if (n == "user_agent" && o.Arity() == 1) {
      headers.emplace("User-Agent", TextOrThrow(c, o.Arg(0), "atom"));
    }
    // Other SWI-Prolog options (proxy, cert_verify_hook, ...) have no meaning here.
  }
  RefuseWithoutFileAccess(c, "http_open", 3, url_t);
  if (url->rfind("https://", 0) == 0) {
    TermRef a[2] = {c.MakeAtom("http_url"), url_t};
    Fail(c, c.MakeCompound("domain_error", a),
         "https:// is not supported: somkb's http_open/3 has no TLS client; use an http:// URL");
  }
  if (url->rfind("http://", 0) != 0) {
    TermRef a[2] = {c.MakeAtom("http_url"), url_t};
    Fail(c, c.MakeCompound("domain_error", a), "http_open/3 reads http:// URLs only");
  }
  std::string rest = url->substr(7);
  size_t slash = rest.find('/');
  std::string host_port = rest.substr(0, slash);
  std::string path = slash == std::string::npos ? "/" : rest.substr(slash);
  if (host_port.empty()) {
    TermRef a[2] = {c.MakeAtom("http_url"), url_t};
    Fail(c, c.MakeCompound("domain_error", a), "the URL names no host");
  }
  httplib::Client cli("http://" + host_port);
  auto secs = static_cast<time_t>(timeout);
  auto usecs = static_cast<time_t>((timeout - static_cast<double>(secs)) * 1e6);
  cli.set_connection_timeout(secs, usecs);
  cli.set_read_timeout(secs, usecs);
  cli.set_follow_location(true);
  httplib::Result res = cli.Get(path, headers);
  if (!res) {
    TermRef a[2] = {c.MakeAtom("url"), url_t};
    Fail(c, c.MakeCompound("existence_error", a),
         "cannot fetch " + *url + ": " + httplib::to_string(res.error()));
  }
  if (status_out) {
    if (!c.Unify(*status_out, c.MakeInt(res->status))) return false;
  } else if (res->status >= 400) {
    TermRef a[2] = {c.MakeAtom("url"), url_t};
    TermRef st[2] = {c.MakeInt(res->status), c.MakeAtom(res->reason)};
    TermRef pi[2] = {c.MakeAtom("http_open"), c.MakeInt(3)};
    TermRef ctx[2] = {c.MakeCompound("/", pi), c.MakeCompound("status", st)};
    TermRef err[2] = {c.MakeCompound("existence_error", a), c.MakeCompound("context", ctx)};
    c.Throw(c.MakeCompound("error", err));
  }
  if (size_out && !c.Unify(*size_out, c.MakeInt(static_cast<int64_t>(res->body.size()))))
    return false;
  if (final_url && !c.Unify(*final_url, c.MakeAtom(res->location.empty() ? *url : res->location)))
    return false;
  c.machine()->Charge(res->body.size());  // the body is held until the stream closes
  return c.UnifyArg(1, OpenMemoryInput(c, std::move(res->body), *url));
}

}  // namespace

void RegisterHttpOpenBuiltins(BuiltinRegistry& r) { r.AddDet("http_open", 3, HttpOpen); }

}  // namespace somkb::engine::library
