// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: a whole server session. Each input line is a request
// decoded as the server decodes it and run against one in-memory KB through
// the server's backend (KbBackend), with small limits: asks (any goal, so
// the engine, the rdf predicates and the answer encoding), tells, forgets,
// perceives, stats. Loads and imports (file paths) are skipped. Every line
// must end in a reply value or an error status, never a crash or a hang.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <variant>

#include "somkb/reason/knowledge_base.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/protocol.h"

using namespace somkb;
using namespace somkb::server;

namespace {

KbBackend& SessionKb() {
  static auto* kb = reason::KnowledgeBase::OpenMemory().value().release();
  static auto* backend = new KbBackend(kb);
  return *backend;
}

void RunAsk(const AskRequest& a) {
  AskSpec spec;
  spec.query = a.query;
  spec.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  spec.text_format = a.text_format;
  spec.max_inferences = 200000;
  spec.max_memory_bytes = 16u << 20;
  spec.read_only = a.read_only;
  auto cursor = SessionKb().Ask(spec);
  if (!cursor.ok()) return;
  Bindings b;
  for (int i = 0; i < 16; ++i) {
    b.clear();
    auto more = (*cursor)->Next(&b);
    if (!more.ok() || !*more) break;
    std::string line;
    AppendSolution(RequestId(), b, &line);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  for (int n = 0; n < 16 && !all.empty(); ++n) {
    const size_t nl = all.find('\n');
    std::string_view line = all.substr(0, nl);
    all = nl == std::string_view::npos ? std::string_view() : all.substr(nl + 1);
    auto decoded = DecodeRequest(line);
    auto* req = std::get_if<Request>(&decoded);
    if (req == nullptr) continue;
    std::visit(
        [](const auto& body) {
          using T = std::decay_t<decltype(body)>;
          if constexpr (std::is_same_v<T, AskRequest>) {
            RunAsk(body);
          } else if constexpr (std::is_same_v<T, TellRequest>) {
            (void)SessionKb().Tell(body);
          } else if constexpr (std::is_same_v<T, ForgetRequest>) {
            (void)SessionKb().Forget(body);
          } else if constexpr (std::is_same_v<T, PerceiveRequest>) {
            (void)SessionKb().Perceive(body);
          } else if constexpr (std::is_same_v<T, StatsRequest>) {
            (void)SessionKb().Stats();
          }
        },
        req->body);
  }
  return 0;
}
