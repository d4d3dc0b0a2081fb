// SPDX-License-Identifier: BSD-3-Clause
//
// CallContext: the foreign-predicate view of a running query.
#include <vector>

#include "engine/atom_table.h"
#include "engine/builtins.h"
#include "engine/machine.h"
#include "engine/reader.h"
#include "engine/term_copy.h"

namespace somkb::engine {

using internal::Cell;
using internal::Machine;

TermRef CallContext::Arg(uint32_t i) const { return TermRef(&m_->heap(), m_->args()[i]); }

const std::any& CallContext::user_context() const { return m_->options().user_context; }

bool CallContext::Unify(TermRef a, TermRef b) { return m_->Unify(a.cell(), b.cell()); }

TermRef CallContext::MakeVar() { return TermRef(&m_->heap(), m_->NewVar()); }
TermRef CallContext::MakeAtom(std::string_view name) {
  // An atom is never freed: a long one is charged before it exists.
  if (name.size() > 4096) m_->Charge(name.size() * 2);
  return TermRef(&m_->heap(), internal::MakeAtomCell(internal::Intern(name)));
}
TermRef CallContext::MakeAtom(AtomId atom) {
  return TermRef(&m_->heap(), internal::MakeAtomCell(atom));
}
TermRef CallContext::MakeNil() { return MakeAtom(internal::Atoms().nil); }
TermRef CallContext::MakeInt(int64_t value) {
  return TermRef(&m_->heap(), internal::MakeIntCell(value));
}
TermRef CallContext::MakeFloat(double value) {
  return TermRef(&m_->heap(), internal::MakeFloatCell(value));
}
TermRef CallContext::MakeString(std::string_view text) {
  if (text.size() > 4096) m_->Charge(text.size());
  return TermRef(&m_->heap(), internal::PushString(m_->heap(), text));
}
TermRef CallContext::MakeCompound(std::string_view name, std::span<const TermRef> args) {
  return MakeCompound(internal::Intern(name), args);
}
TermRef CallContext::MakeCompound(AtomId name, std::span<const TermRef> args) {
  if (args.empty()) return MakeAtom(name);
  std::vector<Cell> cells;
  cells.reserve(args.size());
  for (const TermRef& a : args) cells.push_back(a.cell());
  return TermRef(&m_->heap(), m_->NewCompound(name, cells));
}
TermRef CallContext::MakeList(std::span<const TermRef> items) { return MakeList(items, MakeNil()); }
TermRef CallContext::MakeList(std::span<const TermRef> items, TermRef tail) {
  return TermRef(&m_->heap(), m_->NewList(items, tail.cell()));
}
TermRef CallContext::Import(const OwnedTerm& term) {
  Cell c = internal::CopyTermInto(term.cells(), term.root(), m_->heap());
  return TermRef(&m_->heap(), c);
}

int CallContext::Compare(TermRef a, TermRef b) const { return m_->Compare(a.cell(), b.cell()); }

std::string CallContext::ToText(TermRef t, const WriteOptions& options) const {
  return m_->TermText(t.cell(), options);
}

TermRef CallContext::Parse(std::string_view text,
                           std::vector<std::pair<std::string, TermRef>>* var_names) {
  internal::Reader reader(text, m_->program()->ops(), m_->read_options());
  internal::ReadTerm rt;
  internal::SyntaxError err;
  if (!reader.ReadSingle(m_->heap(), &rt, &err)) ThrowSyntaxError(err.message);
  if (var_names != nullptr) {
    for (const auto& [name, cell] : rt.var_names)
      var_names->emplace_back(name, TermRef(&m_->heap(), cell));
  }
  return TermRef(&m_->heap(), rt.term);
}

void CallContext::Write(std::string_view text) { m_->Write(text); }
void CallContext::BeginCapture() { m_->captures().emplace_back(); }
std::string CallContext::EndCapture() {
  std::string s = std::move(m_->captures().back());
  m_->captures().pop_back();
  return s;
}

namespace {
Cell A(std::string_view s) { return internal::MakeAtomCell(internal::Intern(s)); }
}  // namespace

void CallContext::ThrowInstantiationError() {
  m_->ThrowError(internal::MakeAtomCell(internal::Atoms().instantiation_error), m_->NewVar());
}
void CallContext::ThrowTypeError(std::string_view type, TermRef culprit) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().type_error, {A(type), culprit.cell()}),
                 m_->NewVar());
}
void CallContext::ThrowDomainError(std::string_view domain, TermRef culprit) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().domain_error, {A(domain), culprit.cell()}),
                 m_->NewVar());
}
void CallContext::ThrowExistenceError(std::string_view kind, TermRef culprit) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().existence_error, {A(kind), culprit.cell()}),
                 m_->NewVar());
}
void CallContext::ThrowPermissionError(std::string_view action,
                                       std::string_view type,
                                       TermRef culprit) {
  m_->ThrowError(
      m_->NewCompound(internal::Atoms().permission_error, {A(action), A(type), culprit.cell()}),
      m_->NewVar());
}
void CallContext::ThrowRepresentationError(std::string_view what) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().representation_error, {A(what)}), m_->NewVar());
}
void CallContext::ThrowEvaluationError(std::string_view what) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().evaluation_error, {A(what)}), m_->NewVar());
}
void CallContext::ThrowResourceError(std::string_view what) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().resource_error, {A(what)}), m_->NewVar());
}
void CallContext::ThrowSyntaxError(std::string_view message) {
  m_->ThrowError(m_->NewCompound(internal::Atoms().syntax_error, {A(message)}), m_->NewVar());
}
void CallContext::ThrowError(TermRef formal) { m_->ThrowError(formal.cell(), m_->NewVar()); }
void CallContext::Throw(TermRef ball) { m_->ThrowBall(ball.cell()); }

TermRef CallContext::Flag(std::string_view name) {
  Cell v = internal::FlagValueForApi(*m_, internal::Intern(name));
  if (v.tag == internal::kUnset) return MakeVar();
  return TermRef(&m_->heap(), v);
}

}  // namespace somkb::engine
