// SPDX-License-Identifier: BSD-3-Clause
//
// Terms of the Prolog engine: the process-wide atom table, the 16-byte cell
// every term is made of, TermRef (a read-only view of a term inside a query's
// heap or inside an OwnedTerm) and OwnedTerm (a self-contained copy that can
// be kept across queries and threads).
//
// Thread safety: the atom table is safe to use from any thread. A TermRef is
// used by one thread; it stays valid until the engine next runs Prolog code
// for its query (Query::Next(), or the return of the foreign predicate that
// received it), because garbage collection moves cells. Copy what must live
// longer into an OwnedTerm. An OwnedTerm is an immutable value.
#pragma once

#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace somkb::engine {

// Index of an atom in the process-wide atom table; atoms are never freed.
using AtomId = uint32_t;

// Returns the id of the atom with text `name`, adding it when new.
AtomId InternAtom(std::string_view name);
// The text of an atom; the view stays valid for the life of the process.
std::string_view AtomName(AtomId id);

namespace internal {

// Cell tags. A term is one cell; compound terms and strings own a block of
// cells in the same store that a kStr/kString cell points to.
enum Tag : uint8_t {
  kRef = 0,           // value: index of the cell referred to; an unbound variable refers to itself
  kAtom = 1,          // value: AtomId
  kInt = 2,           // value: int64 (bit pattern)
  kFloat = 3,         // value: double (bit pattern)
  kStr = 4,           // value: index of the kFunctor cell of a compound term
  kFunctor = 5,       // value: AtomId of the name, aux: arity; the arguments follow it
  kString = 6,        // value: index of the kStringHeader cell
  kStringHeader = 7,  // aux: length in bytes; ceil(len/8) kRaw cells of bytes follow
  kRaw = 8,           // value: untyped payload (string bytes, frame fields); never a term
  kUnset = 9,         // a clause-variable slot not yet given a value (engine internal)
  kVarSlot = 10,      // in a compiled clause: value is the variable's slot number
  kFrame = 11,        // header of an engine-internal block; aux: block size in cells
};

// One word of term memory: 16 bytes, no heap allocation per node.
struct Cell {
  uint64_t value = 0;
  uint32_t aux = 0;
  // A Tag, held in 32 bits: with all 16 bytes being members the compiler
  // copies a Cell as whole words (with implicit padding it copied 13 bytes as
  // two overlapping moves, which stalled store forwarding), and unlike a
  // byte-sized member, a store to it cannot alias other memory (a char-typed
  // store may alias anything, so every heap write made the compiler reload
  // the heap's base pointer).
  uint32_t tag = kRef;
};
static_assert(sizeof(Cell) == 16);

// The cell array every term store uses (a query's heap, an OwnedTerm, a
// clause). A std::vector<Cell> in all but speed: pushes and growth are
// inlined with the reallocation kept out of line, and Grow(n) extends it by n
// cells without initialising them, for callers that write them at once
// (frames, compound terms). std::vector's resize and emplace_back were
// out-of-line calls on the solver's hottest paths.
class CellVec {
 public:
  using value_type = Cell;
  CellVec() = default;
  CellVec(size_t n, const Cell& v) { resize(n, v); }
  CellVec(std::initializer_list<Cell> cells) {
    reserve(cells.size());
    for (const Cell& c : cells) push_back(c);
  }
  CellVec(const CellVec& o) { *this = o; }
  CellVec(CellVec&& o) noexcept : data_(o.data_), size_(o.size_), cap_(o.cap_) {
    o.data_ = nullptr;
    o.size_ = o.cap_ = 0;
  }
  CellVec& operator=(const CellVec& o) {
    if (this != &o) {
      clear();
      reserve(o.size_);
      if (o.size_ != 0) std::memcpy(static_cast<void*>(data_), o.data_, o.size_ * sizeof(Cell));
      size_ = o.size_;
    }
    return *this;
  }
  CellVec& operator=(CellVec&& o) noexcept {
    if (this != &o) {
      ::operator delete(data_);
      data_ = o.data_;
      size_ = o.size_;
      cap_ = o.cap_;
      o.data_ = nullptr;
      o.size_ = o.cap_ = 0;
    }
    return *this;
  }
  ~CellVec() { ::operator delete(data_); }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  size_t capacity() const { return cap_; }
  Cell* data() { return data_; }
  const Cell* data() const { return data_; }
  Cell& operator[](size_t i) { return data_[i]; }
  const Cell& operator[](size_t i) const { return data_[i]; }
  Cell& back() { return data_[size_ - 1]; }
  const Cell& back() const { return data_[size_ - 1]; }
  Cell* begin() { return data_; }
  Cell* end() { return data_ + size_; }
  const Cell* begin() const { return data_; }
  const Cell* end() const { return data_ + size_; }

  void push_back(const Cell& c) {
    if (size_ == cap_) [[unlikely]]
      Realloc(size_ + 1);
    data_[size_++] = c;
  }
  void emplace_back(const Cell& c) { push_back(c); }
  void pop_back() { --size_; }
  void clear() { size_ = 0; }
  // Extends by n cells left uninitialised; returns the index of the first.
  size_t Grow(size_t n) {
    if (cap_ - size_ < n) [[unlikely]]
      Realloc(size_ + n);
    size_t at = size_;
    size_ += n;
    return at;
  }
  void resize(size_t n) { resize(n, Cell{}); }
  void resize(size_t n, const Cell& v) {
    if (n > size_) {
      size_t at = Grow(n - size_);
      for (size_t i = at; i < n; ++i) data_[i] = v;
    }
    size_ = n;
  }
  void reserve(size_t n) {
    if (n > cap_) Resize(n);
  }
  void shrink_to_fit() {
    if (cap_ > size_) Resize(size_);
  }
  void swap(CellVec& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(cap_, o.cap_);
  }

 private:
  // Grows the capacity geometrically to at least `need`.
  [[gnu::noinline]] void Realloc(size_t need) {
    size_t cap = cap_ < 4 ? 4 : cap_ * 2;
    Resize(cap < need ? need : cap);
  }
  void Resize(size_t cap) {
    if (size_ >= kPolledCopyCells) return ResizePolled(cap);
    Cell* fresh = cap == 0 ? nullptr : static_cast<Cell*>(::operator new(cap * sizeof(Cell)));
    if (size_ != 0) std::memcpy(static_cast<void*>(fresh), data_, size_ * sizeof(Cell));
    ::operator delete(data_);
    data_ = fresh;
    cap_ = cap;
  }

  // Past this many cells (32 MiB) a reallocation copies in pieces and
  // polls the running query's limits between them: copying and faulting in
  // a heap of hundreds of MB is 100+ ms with no other poll in between.
  static constexpr size_t kPolledCopyCells = size_t{1} << 21;
  void ResizePolled(size_t cap);  // term_copy.cc

  Cell* data_ = nullptr;
  size_t size_ = 0;
  size_t cap_ = 0;
};

}  // namespace internal

// What a term is, after following variable bindings.
enum class TermKind { kVariable, kAtom, kInteger, kFloat, kString, kCompound };

// Options of the term writer (write/1, print/1, writeq/1, write_canonical/1, write_term/2).
struct WriteOptions {
  bool quoted = true;       // quote atoms and strings where needed (writeq)
  bool ignore_ops = false;  // write operators in canonical f(A,B) form
  bool number_vars = true;  // write '$VAR'(N) as A, B, ... Z, A1, ...
  int max_depth = 0;        // 0: unlimited; deeper subterms print as ...
  bool brace_terms = true;  // write {}(X) as {X}
};

// A read-only view of a term: dereferenced on construction.
class TermRef {
 public:
  TermRef() = default;
  TermRef(const internal::CellVec* store, internal::Cell cell);

  TermKind kind() const;
  bool IsVar() const { return kind() == TermKind::kVariable; }
  bool IsAtom() const { return cell_.tag == internal::kAtom; }
  bool IsInt() const { return cell_.tag == internal::kInt; }
  bool IsFloat() const { return cell_.tag == internal::kFloat; }
  bool IsNumber() const { return IsInt() || IsFloat(); }
  bool IsString() const { return cell_.tag == internal::kString; }
  bool IsCompound() const { return cell_.tag == internal::kStr; }
  bool IsAtomic() const { return IsAtom() || IsNumber() || IsString(); }
  bool IsCallable() const { return IsAtom() || IsCompound(); }
  bool IsNil() const;       // the atom []
  bool IsListCell() const;  // '.'(H, T) (ISO list functor), written [H|T]

  AtomId atom() const;                // requires IsAtom()
  std::string_view AtomText() const;  // requires IsAtom()
  int64_t IntValue() const;           // requires IsInt()
  double FloatValue() const;          // requires IsFloat()
  double NumberValue() const;         // int or float as double; requires IsNumber()
  std::string StringValue() const;    // requires IsString() (a copy of the text)
  AtomId NameAtom() const;            // compound name; requires IsCompound()
  std::string_view Name() const;      // compound name; requires IsCompound()
  uint32_t Arity() const;             // 0 unless IsCompound()
  TermRef Arg(uint32_t i) const;      // i in [0, Arity()); requires IsCompound()
  // False if the term contains itself (a rational tree, made by X = f(X)):
  // a walk over its arguments would never end. Linear in the term's size.
  bool IsAcyclic() const;

  // Writes the term as writeq/1 does (or as `options` say). Variables print as
  // _G<n>; a cyclic term prints as SWI-Prolog's @(S_1,[S_1=f(S_1)]).
  std::string ToString() const;
  std::string ToString(const WriteOptions& options) const;

  // Engine internals.
  const internal::Cell& cell() const { return cell_; }
  const internal::CellVec* store() const { return store_; }

 private:
  const internal::CellVec* store_ = nullptr;
  internal::Cell cell_;
};

// A self-contained immutable term: its own cells, safe to keep and share.
class OwnedTerm {
 public:
  OwnedTerm();  // the atom []
  // Copies `term` (and everything it refers to). Unbound variables become
  // fresh variables local to the copy (shared occurrences stay shared).
  static OwnedTerm Copy(TermRef term);
  // A finite term for `term`: a cyclic term as @(Template, [S_1=Value_1, ...])
  // (SWI-Prolog's factorisation, S_i fresh variables), any other as Copy().
  // For code that walks an answer's arguments (JSON encoders).
  static OwnedTerm Finite(TermRef term);
  static OwnedTerm Atom(std::string_view name);
  static OwnedTerm Int(int64_t value);
  static OwnedTerm Float(double value);
  static OwnedTerm String(std::string_view text);
  static OwnedTerm Var();  // a fresh variable
  static OwnedTerm Compound(std::string_view name, const std::vector<OwnedTerm>& args);
  static OwnedTerm List(const std::vector<OwnedTerm>& items);

  TermRef ref() const { return TermRef(&cells_, root_); }
  std::string ToString() const { return ref().ToString(); }

  // Engine internals.
  const internal::CellVec& cells() const { return cells_; }
  internal::Cell root() const { return root_; }
  OwnedTerm(internal::CellVec cells, internal::Cell root) : cells_(std::move(cells)), root_(root) {}

 private:
  internal::CellVec cells_;
  internal::Cell root_;
};

}  // namespace somkb::engine
