// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/engine/term.h"

#include <unordered_map>

#include "engine/atom_table.h"
#include "engine/cells.h"
#include "engine/term_copy.h"
#include "engine/writer.h"
#include "somkb/base/check.h"

namespace somkb::engine {

using internal::Cell;
using internal::Deref;

TermRef::TermRef(const internal::CellVec* store, Cell cell) : store_(store), cell_(cell) {
  if (store_ != nullptr) cell_ = Deref(*store_, cell);
}

TermKind TermRef::kind() const {
  switch (cell_.tag) {
    case internal::kAtom:
      return TermKind::kAtom;
    case internal::kInt:
      return TermKind::kInteger;
    case internal::kFloat:
      return TermKind::kFloat;
    case internal::kString:
      return TermKind::kString;
    case internal::kStr:
      return TermKind::kCompound;
    default:
      return TermKind::kVariable;
  }
}

bool TermRef::IsNil() const { return IsAtom() && atom() == internal::Atoms().nil; }
bool TermRef::IsListCell() const {
  return IsCompound() && NameAtom() == internal::Atoms().dot && Arity() == 2;
}
AtomId TermRef::atom() const { return internal::AtomOf(cell_); }
std::string_view TermRef::AtomText() const { return internal::Name(atom()); }
int64_t TermRef::IntValue() const { return internal::IntOf(cell_); }
double TermRef::FloatValue() const { return internal::FloatOf(cell_); }
double TermRef::NumberValue() const {
  return IsInt() ? static_cast<double>(IntValue()) : FloatValue();
}
std::string TermRef::StringValue() const { return internal::StringText(*store_, cell_); }
AtomId TermRef::NameAtom() const { return internal::AtomOf((*store_)[cell_.value]); }
std::string_view TermRef::Name() const { return internal::Name(NameAtom()); }
uint32_t TermRef::Arity() const { return IsCompound() ? (*store_)[cell_.value].aux : 0; }
TermRef TermRef::Arg(uint32_t i) const {
  SOMKB_CHECK(i < Arity());
  return TermRef(store_, (*store_)[cell_.value + 1 + i]);
}

std::string TermRef::ToString() const { return ToString(WriteOptions{}); }
std::string TermRef::ToString(const WriteOptions& options) const {
  std::string out;
  static const internal::CellVec kEmpty;
  internal::WriteTerm(out, store_ ? *store_ : kEmpty, cell_, options, internal::DefaultOps());
  return out;
}

OwnedTerm::OwnedTerm() : root_(internal::MakeAtomCell(internal::Atoms().nil)) {}

bool TermRef::IsAcyclic() const { return store_ == nullptr || internal::IsAcyclic(*store_, cell_); }

namespace {
// An OwnedTerm may outlive the query whose atoms it holds: they are pinned.
OwnedTerm Pinned(internal::CellVec cells, Cell root) {
  internal::PinCells(cells.data(), cells.size());
  internal::PinCells(&root, 1);
  return OwnedTerm(std::move(cells), root);
}
}  // namespace

OwnedTerm OwnedTerm::Copy(TermRef term) {
  internal::CellVec cells;
  Cell root = term.cell();
  if (term.store() != nullptr) root = internal::CopyTermInto(*term.store(), term.cell(), cells);
  return Pinned(std::move(cells), root);
}
OwnedTerm OwnedTerm::Finite(TermRef term) {
  if (term.store() == nullptr || term.IsAcyclic()) return Copy(term);
  internal::CellVec cells;
  std::vector<std::pair<Cell, Cell>> bindings;
  Cell tmpl = internal::FactorCycles(*term.store(), term.cell(), cells, &bindings);
  Cell list = internal::MakeAtomCell(internal::Atoms().nil);
  for (size_t i = bindings.size(); i-- > 0;) {
    const uint64_t eq = cells.size();
    cells.push_back(internal::MakeFunctorCell(internal::Atoms().equals, 2));
    cells.push_back(bindings[i].first);
    cells.push_back(bindings[i].second);
    const uint64_t cons = cells.size();
    cells.push_back(internal::MakeFunctorCell(internal::Atoms().dot, 2));
    cells.push_back(internal::MakeStrCell(eq));
    cells.push_back(list);
    list = internal::MakeStrCell(cons);
  }
  const uint64_t root = cells.size();
  cells.push_back(internal::MakeFunctorCell(internal::Intern("@"), 2));
  cells.push_back(tmpl);
  cells.push_back(list);
  return Pinned(std::move(cells), internal::MakeStrCell(root));
}
OwnedTerm OwnedTerm::Atom(std::string_view name) {
  internal::AtomScopeGuard pin(nullptr);
  return OwnedTerm({}, internal::MakeAtomCell(internal::Intern(name)));
}
OwnedTerm OwnedTerm::Int(int64_t value) { return OwnedTerm({}, internal::MakeIntCell(value)); }
OwnedTerm OwnedTerm::Float(double value) { return OwnedTerm({}, internal::MakeFloatCell(value)); }
OwnedTerm OwnedTerm::String(std::string_view text) {
  internal::CellVec cells;
  Cell root = internal::PushString(cells, text);
  return OwnedTerm(std::move(cells), root);
}
OwnedTerm OwnedTerm::Var() {
  internal::CellVec cells{internal::MakeRef(0)};
  return OwnedTerm(std::move(cells), internal::MakeRef(0));
}
OwnedTerm OwnedTerm::Compound(std::string_view name, const std::vector<OwnedTerm>& args) {
  if (args.empty()) return Atom(name);
  internal::AtomScopeGuard pin(nullptr);
  internal::CellVec cells;
  cells.push_back(
      internal::MakeFunctorCell(internal::Intern(name), static_cast<uint32_t>(args.size())));
  cells.resize(1 + args.size());
  for (size_t i = 0; i < args.size(); ++i) {
    Cell c = internal::CopyTermInto(args[i].cells_, args[i].root_, cells);
    cells[1 + i] = c;
  }
  return OwnedTerm(std::move(cells), internal::MakeStrCell(0));
}
OwnedTerm OwnedTerm::List(const std::vector<OwnedTerm>& items) {
  OwnedTerm out;
  for (size_t i = items.size(); i-- > 0;) out = Compound(".", {items[i], out});
  return out;
}

}  // namespace somkb::engine
