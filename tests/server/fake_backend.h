// SPDX-License-Identifier: BSD-3-Clause
//
// FakeBackend: a small, real backend for server tests. Its "goals" are a
// few fixed forms, enough to drive every server path:
//   count(N)        N solutions {"X": i}
//   triples         every told triple, {"S","P","O"}
//   subject(S)      the told triples with subject S, {"P","O"}
//   slow(MS)        one solution after MS milliseconds
//   loop            runs until its deadline or cancel
//   alloc           allocates until 64 MiB, then resource error
//   wait_cancel     blocks until cancelled (counts cancellations seen)
// anything else is a syntax error. Tells are kept in snapshots (a shared_ptr
// swapped per tell), and, when a journal path is given, appended to it and
// fdatasync'ed before the tell returns, so a crash loses nothing acked.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "somkb/server/backend.h"

namespace somkb::server::testing {

struct FakeTriple {
  std::string s, p, o;
};
using FakeSnapshot = std::vector<FakeTriple>;

class FakeBackend : public Backend {
 public:
  explicit FakeBackend(std::string journal = "") : journal_(std::move(journal)) {
    auto snap = std::make_shared<FakeSnapshot>();
    if (!journal_.empty()) {
      std::ifstream in(journal_);
      std::string line;
      while (std::getline(in, line)) {
        // Only whole records (a torn last line from a crash is ignored).
        if (line.size() < 2 || line.back() != '$') continue;
        auto a = line.find('\t'), b = line.find('\t', a + 1), c = line.find('\t', b + 1);
        if (a == std::string::npos || b == std::string::npos || c == std::string::npos) continue;
        snap->push_back(
            {line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1, c - b - 1)});
      }
      fd_ = open(journal_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
    }
    snap_ = std::move(snap);
  }
  ~FakeBackend() override {
    if (fd_ >= 0) close(fd_);
  }

  std::atomic<int> cancels_seen{0};
  std::atomic<int> asks_started{0};
  std::atomic<int> waits_started{0};  // wait_cancel cursors blocked in Next()
  std::atomic<int> tell_delay_ms{0};

  std::shared_ptr<const FakeSnapshot> snapshot() const {
    std::lock_guard<std::mutex> lock(mu_);
    return snap_;
  }

  Result<std::unique_ptr<AskCursor>> Ask(const AskSpec& spec) override;

  Result<WriteResult> Tell(const TellRequest& r) override {
    if (r.clauses) {
      if (r.clauses->find(":-") == 0)
        return InvalidArgumentError("syntax error at column 1: clause without head");
      return WriteResult{1, nlohmann::json::object()};
    }
    std::string rec;
    for (const auto& t : r.triples)
      rec += t.subject.text + "\t" + t.predicate.text + "\t" + t.object.text + "\t$\n";
    if (tell_delay_ms.load() > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(tell_delay_ms.load()));
    if (fd_ >= 0) {
      if (write(fd_, rec.data(), rec.size()) != static_cast<ssize_t>(rec.size()) ||
          fdatasync(fd_) != 0)
        return IOError("journal write failed");
    }
    std::lock_guard<std::mutex> lock(mu_);
    auto next = std::make_shared<FakeSnapshot>(*snap_);
    for (const auto& t : r.triples)
      next->push_back({t.subject.text, t.predicate.text, t.object.text});
    snap_ = std::move(next);
    return WriteResult{r.triples.size(), nlohmann::json::object()};
  }
  Result<WriteResult> Forget(const ForgetRequest& r) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto next = std::make_shared<FakeSnapshot>();
    uint64_t removed = 0;
    for (const auto& t : *snap_) {
      bool hit = false;
      for (const auto& p : r.patterns) {
        auto m = [](const RdfNode& n, const std::string& v) {
          return n.kind == RdfNode::Kind::kAny || n.text == v;
        };
        if (m(p.subject, t.s) && m(p.predicate, t.p) && m(p.object, t.o)) hit = true;
      }
      if (hit)
        ++removed;
      else
        next->push_back(t);
    }
    snap_ = std::move(next);
    return WriteResult{removed, nlohmann::json::object()};
  }
  Result<WriteResult> Perceive(const PerceiveRequest& r) override {
    TellRequest t;
    t.triples.push_back({{RdfNode::Kind::kIri, r.object, "", ""},
                         {RdfNode::Kind::kIri, "perceivedAt", "", ""},
                         {RdfNode::Kind::kLiteral, std::to_string(r.pose[3]), "", ""}});
    SOMKB_ASSIGN_OR_RETURN(WriteResult w, Tell(t));
    w.extra["perception"] = "perception_of_" + r.object;
    return w;
  }
  Result<WriteResult> Load(const LoadRequest& r) override {
    return NotFoundError("cannot open '" + r.path + "': no such file");
  }
  Result<nlohmann::json> Stats() override {
    return nlohmann::json{{"triples", snapshot()->size()}};
  }

 private:
  std::string journal_;
  int fd_ = -1;
  mutable std::mutex mu_;
  std::shared_ptr<const FakeSnapshot> snap_;
};

class FakeCursor : public AskCursor {
 public:
  enum class Mode { kCount, kTriples, kSubject, kSlow, kLoop, kAlloc, kWaitCancel };
  FakeCursor(FakeBackend* b,
             AskSpec spec,
             Mode mode,
             uint64_t n,
             std::string arg,
             std::shared_ptr<const FakeSnapshot> snap)
      : b_(b),
        spec_(std::move(spec)),
        mode_(mode),
        n_(n),
        arg_(std::move(arg)),
        snap_(std::move(snap)) {}

  Result<bool> Next(Bindings* out) override {
    auto check = [&]() -> Status {
      if (spec_.cancel && spec_.cancel->load()) return CancelledError("cancelled");
      if (std::chrono::steady_clock::now() > spec_.deadline)
        return DeadlineExceededError("time limit");
      return Status::Ok();
    };
    switch (mode_) {
      case Mode::kCount:
        if (i_ >= n_) return false;
        out->emplace_back("X", i_++);
        return true;
      case Mode::kTriples:
      case Mode::kSubject:
        while (i_ < snap_->size()) {
          const FakeTriple& t = (*snap_)[i_++];
          if (mode_ == Mode::kSubject && t.s != arg_) continue;
          if (mode_ == Mode::kTriples) out->emplace_back("S", t.s);
          out->emplace_back("P", t.p);
          out->emplace_back("O", t.o);
          return true;
        }
        return false;
      case Mode::kSlow: {
        if (i_++ > 0) return false;
        auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(n_);
        while (std::chrono::steady_clock::now() < until) {
          SOMKB_RETURN_IF_ERROR(check());
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        out->emplace_back("X", "done");
        return true;
      }
      case Mode::kLoop:
        for (uint64_t k = 0;; ++k) {
          spin_.store(k, std::memory_order_relaxed);
          if ((k & 0xffff) == 0) SOMKB_RETURN_IF_ERROR(check());
        }
      case Mode::kAlloc: {
        std::vector<std::string> hog;
        for (size_t total = 0;; total += 1 << 20) {
          if (total >= (64u << 20))
            return ResourceExhaustedError("memory limit of 64 MiB exceeded");
          hog.emplace_back(1 << 20, 'x');
          SOMKB_RETURN_IF_ERROR(check());
        }
      }
      case Mode::kWaitCancel:
        b_->waits_started.fetch_add(1);
        for (;;) {
          if (spec_.cancel && spec_.cancel->load()) {
            b_->cancels_seen.fetch_add(1);
            return CancelledError("cancelled");
          }
          if (std::chrono::steady_clock::now() > spec_.deadline)
            return DeadlineExceededError("time limit");
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
    }
    return false;
  }

 private:
  FakeBackend* b_;
  AskSpec spec_;
  Mode mode_;
  uint64_t n_;
  std::string arg_;
  std::shared_ptr<const FakeSnapshot> snap_;
  uint64_t i_ = 0;
  std::atomic<uint64_t> spin_{0};
};

inline Result<std::unique_ptr<AskCursor>> FakeBackend::Ask(const AskSpec& spec) {
  asks_started.fetch_add(1);
  std::string q = spec.query;
  while (!q.empty() && (q.back() == '.' || q.back() == ' ')) q.pop_back();
  using M = FakeCursor::Mode;
  auto make = [&](M m, uint64_t n, std::string arg) -> std::unique_ptr<AskCursor> {
    return std::make_unique<FakeCursor>(this, spec, m, n, std::move(arg), snapshot());
  };
  auto num_arg = [&](const std::string& prefix, uint64_t* n) {
    if (q.rfind(prefix, 0) != 0 || q.back() != ')') return false;
    try {
      *n = std::stoull(q.substr(prefix.size(), q.size() - prefix.size() - 1));
    } catch (...) {
      return false;
    }
    return true;
  };
  uint64_t n = 0;
  if (num_arg("count(", &n)) return make(M::kCount, n, "");
  if (num_arg("slow(", &n)) return make(M::kSlow, n, "");
  if (q == "triples") return make(M::kTriples, 0, "");
  if (q == "loop") return make(M::kLoop, 0, "");
  if (q == "alloc") return make(M::kAlloc, 0, "");
  if (q == "wait_cancel") return make(M::kWaitCancel, 0, "");
  if (q.rfind("subject(", 0) == 0 && q.back() == ')')
    return make(M::kSubject, 0, q.substr(8, q.size() - 9));
  return InvalidArgumentError("syntax error: operator expected at column " +
                              std::to_string(q.size() / 2 + 1));
}

}  // namespace somkb::server::testing
