// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: the JSON request decoder of the socket protocol. Each
// input line decodes to a request or a DecodeError (never a throw, crash or
// leak); an ask or tell that decodes re-encodes to a line that decodes to the
// same request.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <variant>

#include "somkb/server/protocol.h"

using namespace somkb::server;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  while (!all.empty()) {
    const size_t nl = all.find('\n');
    std::string_view line = all.substr(0, nl);
    all = nl == std::string_view::npos ? std::string_view() : all.substr(nl + 1);
    auto decoded = DecodeRequest(line);
    auto* req = std::get_if<Request>(&decoded);
    if (req == nullptr) continue;
    if (const auto* ask = std::get_if<AskRequest>(&req->body)) {
      std::string again = EncodeAsk(req->id, *ask);
      again.pop_back();  // '\n'
      auto d2 = DecodeRequest(again);
      const auto* r2 = std::get_if<Request>(&d2);
      const AskRequest* a2 = r2 ? std::get_if<AskRequest>(&r2->body) : nullptr;
      if (a2 == nullptr || a2->query != ask->query || a2->limit != ask->limit ||
          a2->timeout_ms != ask->timeout_ms || a2->text_format != ask->text_format ||
          a2->read_only != ask->read_only) {
        std::fprintf(stderr, "ask does not survive re-encoding: %s\n", again.c_str());
        std::abort();
      }
    } else if (const auto* tell = std::get_if<TellRequest>(&req->body)) {
      std::string again = EncodeTell(req->id, *tell);
      again.pop_back();
      auto d2 = DecodeRequest(again);
      const auto* r2 = std::get_if<Request>(&d2);
      const TellRequest* t2 = r2 ? std::get_if<TellRequest>(&r2->body) : nullptr;
      if (t2 == nullptr || t2->triples.size() != tell->triples.size() ||
          t2->clauses != tell->clauses || t2->graph != tell->graph) {
        std::fprintf(stderr, "tell does not survive re-encoding: %s\n", again.c_str());
        std::abort();
      }
    }
  }
  return 0;
}
