// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: a whole server session. Each input line is a request
// decoded as the server decodes it and run against one in-memory KB through
// the server's backend (KbBackend): asks (any goal, so the engine, the rdf
// predicates and the answer encoding), tells, forgets, perceives, stats.
// Loads and imports (file paths) are skipped. Every line must end in a reply
// value or an error status, never a crash or a hang.
//
// Speed: with the server's limits (a 200 ms deadline per ask) a looping ask
// made the harness run 2 inputs a second. Here each ask gets a few ms and a
// small inference budget, every input a total time budget, and the KB (the
// bundled ontology and rules, slow to load) is opened once and put back to
// its first state after each input that wrote to it, by undoing the
// commits' deltas; it is opened again only when a change cannot be undone
// that way (rules told, metadata, too many commits, a grown dictionary).
// Nothing here starts a thread.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "somkb/reason/knowledge_base.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/protocol.h"
#include "somkb/store/snapshot.h"

using namespace somkb;
using namespace somkb::server;
using Clock = std::chrono::steady_clock;

namespace {

constexpr auto kAskTime = std::chrono::milliseconds(10);
constexpr auto kInputTime = std::chrono::milliseconds(60);
constexpr uint64_t kAskInferences = 20000;
constexpr uint64_t kAskMemory = 8u << 20;
constexpr int kLinesPerInput = 16;
constexpr int kSolutionsPerAsk = 16;
// Terms told stay in the dictionary after the reset: open anew past this.
constexpr uint64_t kMaxNewTerms = 200000;

class Session {
 public:
  Session() { Open(); }

  KbBackend& backend() { return *backend_; }
  // A tell of clauses changes the rule program, which only a new KB undoes
  // (even a failed one: a directive that raises leaves the clauses before it).
  void ProgramChanged() { program_changed_ = true; }

  // Puts the KB back to the state Open() left.
  void Reset() {
    ++inputs_;
    const store::Snapshot snap = kb_->store().GetSnapshot();
    if (program_changed_) return Open();
    if (snap.version() == base_version_) return;
    if (snap.RuleSourceNames() != base_rules_ || snap.MetaWithPrefix("") != base_meta_ ||
        snap.term_count() > base_terms_ + kMaxNewTerms) {
      return Open();
    }
    std::vector<const store::CommitDelta*> deltas;
    if (!snap.DeltasSince(base_version_, &deltas)) return Open();
    // Each delta lists what really changed, so a quad's net change is -1, 0 or +1.
    std::map<store::Quad, int> net;
    for (const store::CommitDelta* d : deltas) {
      for (const store::Quad& q : d->added) ++net[q];
      for (const store::Quad& q : d->removed) --net[q];
    }
    for (const auto& [q, n] : net) {
      const store::Term s = snap.Get(q.s).ToTerm(), p = snap.Get(q.p).ToTerm(),
                        o = snap.Get(q.o).ToTerm();
      const std::string g(snap.Get(q.g).value);
      if (n > 0) {
        Check(kb_->Forget(s, p, o, g).status(), "forget");
      } else if (n < 0) {
        Check(kb_->Tell(std::vector<reason::Triple>{{s, p, o}}, g), "tell");
      }
    }
    const store::Snapshot after = kb_->store().GetSnapshot();
    // A tell or forget of what the store itself lists must undo exactly.
    if (after.size() != base_size_) {
      std::fprintf(stderr, "session_fuzz: the reset left %llu quads, the KB opened with %llu\n",
                   static_cast<unsigned long long>(after.size()),
                   static_cast<unsigned long long>(base_size_));
      std::abort();
    }
    base_version_ = after.version();
    ++undone_;
  }

  // For the fuzzing log: how often the cheap reset sufficed.
  void PrintCounts() const {
    std::fprintf(stderr,
                 "session_fuzz: %llu inputs, %llu undone by their deltas, %llu KBs opened\n",
                 static_cast<unsigned long long>(inputs_), static_cast<unsigned long long>(undone_),
                 static_cast<unsigned long long>(opened_));
  }

 private:
  void Open() {
    ++opened_;
    program_changed_ = false;
    backend_.reset();
    kb_.reset();
    auto kb = reason::KnowledgeBase::OpenMemory();
    Check(kb.status(), "open");
    kb_ = std::move(kb).value();
    backend_ = std::make_unique<KbBackend>(kb_.get());
    const store::Snapshot snap = kb_->store().GetSnapshot();
    base_version_ = snap.version();
    base_size_ = snap.size();
    base_terms_ = snap.term_count();
    base_rules_ = snap.RuleSourceNames();
    base_meta_ = snap.MetaWithPrefix("");
  }

  static void Check(const Status& st, const char* what) {
    if (st.ok()) return;
    std::fprintf(stderr, "session_fuzz: %s while resetting the KB failed: %s\n", what,
                 st.ToString().c_str());
    std::abort();
  }

  std::unique_ptr<reason::KnowledgeBase> kb_;
  std::unique_ptr<KbBackend> backend_;
  bool program_changed_ = false;
  uint64_t inputs_ = 0, undone_ = 0, opened_ = 0;
  uint64_t base_version_ = 0;
  uint64_t base_size_ = 0;
  uint64_t base_terms_ = 0;
  std::vector<std::string> base_rules_;
  std::map<std::string, std::string> base_meta_;
};

Session& TheSession() {
  static auto* session = [] {
    auto* s = new Session();
    std::atexit([] { TheSession().PrintCounts(); });
    return s;
  }();
  return *session;
}

void RunAsk(KbBackend& kb, const AskRequest& a, Clock::time_point input_end) {
  const Clock::time_point now = Clock::now();
  if (now >= input_end) return;
  AskSpec spec;
  spec.query = a.query;
  auto budget = std::chrono::duration_cast<Clock::duration>(kAskTime);
  if (a.timeout_ms)
    budget = std::min<Clock::duration>(budget, std::chrono::milliseconds(*a.timeout_ms));
  spec.deadline = std::min(input_end, now + budget);
  spec.time = a.time;
  spec.text_format = a.text_format;
  spec.max_inferences = kAskInferences;
  spec.max_memory_bytes = kAskMemory;
  spec.read_only = a.read_only;
  auto cursor = kb.Ask(spec);
  if (!cursor.ok()) return;
  const uint64_t limit =
      a.limit == 0 ? kSolutionsPerAsk : std::min<uint64_t>(a.limit, kSolutionsPerAsk);
  Bindings b;
  for (uint64_t i = 0; i < limit; ++i) {
    b.clear();
    auto more = (*cursor)->Next(&b);
    if (!more.ok() || !*more) break;
    std::string line;
    AppendSolution(RequestId(), b, &line);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Session& session = TheSession();
  KbBackend& kb = session.backend();
  const Clock::time_point input_end = Clock::now() + kInputTime;
  std::string_view all(reinterpret_cast<const char*>(data), size);
  for (int n = 0; n < kLinesPerInput && !all.empty(); ++n) {
    const size_t nl = all.find('\n');
    std::string_view line = all.substr(0, nl);
    all = nl == std::string_view::npos ? std::string_view() : all.substr(nl + 1);
    auto decoded = DecodeRequest(line);
    auto* req = std::get_if<Request>(&decoded);
    if (req == nullptr) continue;
    std::visit(
        [&](const auto& body) {
          using T = std::decay_t<decltype(body)>;
          if constexpr (std::is_same_v<T, AskRequest>) {
            RunAsk(kb, body, input_end);
          } else if constexpr (std::is_same_v<T, TellRequest>) {
            if (body.clauses) session.ProgramChanged();
            (void)kb.Tell(body);
          } else if constexpr (std::is_same_v<T, ForgetRequest>) {
            (void)kb.Forget(body);
          } else if constexpr (std::is_same_v<T, PerceiveRequest>) {
            (void)kb.Perceive(body);
          } else if constexpr (std::is_same_v<T, StatsRequest>) {
            (void)kb.Stats();
          }
        },
        req->body);
  }
  // Each input starts from the same KB: a crash replays from its input alone.
  session.Reset();
  return 0;
}
