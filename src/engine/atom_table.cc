// SPDX-License-Identifier: BSD-3-Clause
#include "engine/atom_table.h"

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "somkb/base/check.h"

namespace somkb::engine {
namespace internal {
namespace {

// Chunk c holds kChunk0 << c names, so ids never move and 40 chunks cover 2^32.
constexpr uint32_t kChunk0Bits = 10;
constexpr int kMaxChunks = 23;

thread_local uint64_t tls_atom_bytes = 0;
thread_local AtomScope* tls_scope = nullptr;

struct Slot {
  std::string name;
  uint32_t refs = 0;  // scopes holding the atom (while not pinned)
  // Read without the lock by PinAtom's fast path; set only under it.
  std::atomic<bool> pinned{true};
};

class AtomTable {
 public:
  AtomId Intern(std::string_view name) {
    AtomScope* scope = tls_scope;
    std::lock_guard<std::mutex> lock(mu_);
    auto it = ids_.find(name);
    if (it != ids_.end()) {
      const AtomId id = it->second;
      if (scope != nullptr) {
        Slot& slot = At(id);
        if (!slot.pinned.load(std::memory_order_relaxed) && scope->owned.insert(id).second)
          ++slot.refs;
      } else {
        Pin(At(id));
      }
      return id;
    }
    AtomId id;
    if (!free_.empty()) {
      id = free_.back();
      free_.pop_back();
    } else {
      id = size_.load(std::memory_order_relaxed);
      auto [chunk, offset] = Locate(id);
      SOMKB_CHECK(chunk < kMaxChunks);
      if (!chunks_[chunk])
        chunks_[chunk] = std::make_unique<Slot[]>(size_t{1} << (kChunk0Bits + chunk));
    }
    Slot& slot = At(id);
    slot.name.assign(name.data(), name.size());
    slot.refs = scope != nullptr ? 1 : 0;
    slot.pinned.store(scope == nullptr, std::memory_order_relaxed);
    if (scope == nullptr)
      ++pinned_;
    else
      scope->owned.insert(id);
    ids_.emplace(std::string_view(slot.name), id);
    if (id == size_.load(std::memory_order_relaxed)) size_.store(id + 1, std::memory_order_release);
    // The name, its slot and its hash-map node.
    tls_atom_bytes += name.size() + sizeof(Slot) + 48;
    return id;
  }
  std::string_view Name(AtomId id) const { return At(id).name; }

  void Release(AtomScope* scope) {
    std::lock_guard<std::mutex> lock(mu_);
    for (AtomId id : scope->owned) {
      Slot& slot = At(id);
      if (slot.pinned.load(std::memory_order_relaxed) || --slot.refs != 0) continue;
      ids_.erase(std::string_view(slot.name));
      std::string().swap(slot.name);  // give the memory back, not only the id
      free_.push_back(id);
    }
    scope->owned.clear();
  }
  void PinId(AtomId id) {
    Slot& slot = At(id);
    if (slot.pinned.load(std::memory_order_acquire)) return;
    std::lock_guard<std::mutex> lock(mu_);
    Pin(slot);
  }
  size_t Live() {
    std::lock_guard<std::mutex> lock(mu_);
    return ids_.size();
  }
  size_t Pinned() {
    std::lock_guard<std::mutex> lock(mu_);
    return pinned_;
  }

 private:
  void Pin(Slot& slot) {
    if (slot.pinned.load(std::memory_order_relaxed)) return;
    slot.pinned.store(true, std::memory_order_release);
    ++pinned_;
  }
  Slot& At(AtomId id) const {
    auto [chunk, offset] = Locate(id);
    return chunks_[chunk][offset];
  }
  static std::pair<uint32_t, uint32_t> Locate(uint32_t id) {
    uint64_t v = (uint64_t{id} >> kChunk0Bits) + 1;
    uint32_t chunk = 63 - __builtin_clzll(v);
    uint64_t start = ((uint64_t{1} << chunk) - 1) << kChunk0Bits;
    return {chunk, static_cast<uint32_t>(id - start)};
  }
  std::mutex mu_;
  std::unordered_map<std::string_view, AtomId> ids_;
  std::array<std::unique_ptr<Slot[]>, kMaxChunks> chunks_;
  std::atomic<uint32_t> size_{0};
  std::vector<AtomId> free_;  // ids of freed atoms, reused first
  size_t pinned_ = 0;
};

AtomTable& Table() {
  static AtomTable* table = new AtomTable();  // never destroyed: atoms outlive everything
  return *table;
}

}  // namespace

AtomId Intern(std::string_view name) { return Table().Intern(name); }
std::string_view Name(AtomId id) { return Table().Name(id); }
uint64_t ThreadAtomBytes() { return tls_atom_bytes; }
AtomScope*& ThreadAtomScope() { return tls_scope; }
void ReleaseAtoms(AtomScope* scope) {
  if (!scope->owned.empty()) Table().Release(scope);
}
void PinAtom(AtomId id) { Table().PinId(id); }
void PinCells(const Cell* cells, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (cells[i].tag == kAtom || cells[i].tag == kFunctor)
      Table().PinId(static_cast<AtomId>(cells[i].value));
  }
}
size_t LiveAtomCount() { return Table().Live(); }
size_t PinnedAtomCount() { return Table().Pinned(); }

const WellKnownAtoms& Atoms() {
  static const WellKnownAtoms atoms = [] {
    // Kept in a static: pinned even when first asked for inside a query.
    AtomScopeGuard no_scope(nullptr);
    WellKnownAtoms a;
    auto I = [](const char* s) { return Intern(s); };
    a.nil = I("[]");
    a.dot = I(".");
    a.comma = I(",");
    a.semicolon = I(";");
    a.arrow = I("->");
    a.soft_arrow = I("*->");
    a.neg = I("\\+");
    a.cut = I("!");
    a.true_ = I("true");
    a.fail = I("fail");
    a.false_ = I("false");
    a.call = I("call");
    a.curly = I("{}");
    a.minus = I("-");
    a.plus = I("+");
    a.error = I("error");
    a.empty = I("");
    a.eof = I("eof");
    a.user = I("user");
    a.end_of_file = I("end_of_file");
    a.var_ = I("var");
    a.colon = I(":");
    a.bar = I("|");
    a.equals = I("=");
    a.caret = I("^");
    a.star = I("*");
    a.slash = I("/");
    a.type_error = I("type_error");
    a.instantiation_error = I("instantiation_error");
    a.domain_error = I("domain_error");
    a.existence_error = I("existence_error");
    a.permission_error = I("permission_error");
    a.representation_error = I("representation_error");
    a.evaluation_error = I("evaluation_error");
    a.resource_error = I("resource_error");
    a.syntax_error = I("syntax_error");
    a.context = I("context");
    a.procedure = I("procedure");
    a.catch_ = I("catch");
    a.findall = I("findall");
    a.on = I("on");
    a.off = I("off");
    a.codes = I("codes");
    a.chars = I("chars");
    a.atom = I("atom");
    a.string = I("string");
    a.integer = I("integer");
    a.float_ = I("float");
    a.number = I("number");
    a.callable = I("callable");
    a.list = I("list");
    a.compound = I("compound");
    a.atomic = I("atomic");
    a.character = I("character");
    a.evaluable = I("evaluable");
    a.zero_divisor = I("zero_divisor");
    a.undefined = I("undefined");
    a.int_overflow = I("int_overflow");
    a.float_overflow = I("float_overflow");
    a.not_less_than_zero = I("not_less_than_zero");
    a.dollar_var = I("$VAR");
    a.system_error = I("system_error");
    a.static_procedure = I("static_procedure");
    a.modify = I("modify");
    a.access = I("access");
    a.private_procedure = I("private_procedure");
    a.max_arity = I("max_arity");
    a.character_code = I("character_code");
    a.text = I("text");
    a.quoted = I("quoted");
    a.ignore_ops = I("ignore_ops");
    a.max_depth = I("max_depth");
    a.variable_names = I("variable_names");
    a.variables = I("variables");
    a.singletons = I("singletons");
    a.number_vars = I("numbervars");
    a.brace_terms = I("brace_terms");
    a.portray = I("portray");
    a.forall = I("forall");
    a.not_provable = I("not_provable");
    a.inferences = I("inferences");
    a.time = I("time");
    a.memory = I("memory");
    a.cancelled = I("cancelled");
    a.stack = I("stack");
    a.dynamic = I("dynamic");
    a.discontiguous = I("discontiguous");
    a.multifile = I("multifile");
    a.initialization = I("initialization");
    a.table = I("table");
    a.op = I("op");
    a.xfx = I("xfx");
    a.xfy = I("xfy");
    a.yfx = I("yfx");
    a.fy = I("fy");
    a.fx = I("fx");
    a.xf = I("xf");
    a.yf = I("yf");
    a.least_sig = I("lsb");
    a.bool_ = I("bool");
    return a;
  }();
  return atoms;
}

}  // namespace internal

// The embedding API's atoms may be kept anywhere (a foreign predicate's
// static): pinned.
AtomId InternAtom(std::string_view name) {
  internal::AtomScopeGuard no_scope(nullptr);
  return internal::Intern(name);
}
std::string_view AtomName(AtomId id) { return internal::Name(id); }

}  // namespace somkb::engine
