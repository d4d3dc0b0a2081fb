// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/som/reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include "somkb/som/vocabulary.h"

namespace somkb::som {
namespace {

using Role = PerceptionReader::Role;
using Input = PerceptionReader::Input;

constexpr std::array<Input, 23> kInputs = [] {
  std::array<Input, 23> a{};
  a[0] = {vocab::kObjectActedOn, Role::kObjectActedOn, 0, {}};
  a[1] = {vocab::kEventOccursAt, Role::kEventOccursAt, 0, {}};
  a[2] = {vocab::kStartTime, Role::kStartTime, 0, {}};
  a[3] = {vocab::kRdfType, Role::kTouch, 0, vocab::kTouchPerception};
  a[4] = {vocab::kDepthOfObject, Role::kDimension, 0, {}};
  a[5] = {vocab::kWidthOfObject, Role::kDimension, 1, {}};
  a[6] = {vocab::kHeightOfObject, Role::kDimension, 2, {}};
  for (int i = 0; i < 16; ++i) {
    a[static_cast<size_t>(7 + i)] = {
        vocab::kMatrixElements[static_cast<size_t>(i)], Role::kMatrixElement, i, {}};
  }
  return a;
}();

// Unit-typed literals ("60.0"^^unit:Centimeter) are not xsd numbers, so
// AsDouble does not know them: read the lexical form as a number.
std::optional<double> Number(const store::TermView& v) {
  if (auto d = v.AsDouble()) return d;
  if (!v.is_literal()) return std::nullopt;
  double x = 0;
  auto [end, ec] = std::from_chars(v.value.data(), v.value.data() + v.value.size(), x);
  if (ec != std::errc() || end != v.value.data() + v.value.size()) return std::nullopt;
  return x;
}

std::array<double, 16> Identity() {
  std::array<double, 16> m{};
  m[0] = m[5] = m[10] = m[15] = 1.0;
  return m;
}

// A subject stated twice (two objects acted on, two start times ...) keeps
// the largest value, so the result does not depend on the order statements
// are fed in (a whole-store scan and a per-object read agree).
template <class V>
void KeepMax(std::unordered_map<std::uint64_t, V>* map, std::uint64_t key, V value) {
  auto [it, inserted] = map->try_emplace(key, value);
  if (!inserted) it->second = std::max(it->second, value);
}

}  // namespace

std::span<const Input> PerceptionReader::Inputs() { return kInputs; }

void PerceptionReader::Add(const Input& input,
                           std::uint64_t s,
                           std::uint64_t o,
                           const store::TermView& object_term) {
  switch (input.role) {
    case Role::kObjectActedOn:
      KeepMax(&object_of_, s, o);
      return;
    case Role::kEventOccursAt:
      KeepMax(&matrix_of_, s, o);
      return;
    case Role::kStartTime: {
      std::optional<double> secs = object_term.is_literal()
                                       ? object_term.AsDouble()
                                       : vocab::SecondsOfTimePoint(object_term.value);
      if (secs) KeepMax(&start_of_, s, *secs);
      return;
    }
    case Role::kMatrixElement: {
      std::optional<double> v = Number(object_term);
      if (!v || input.index < 0 || input.index >= 16) return;
      auto [it, inserted] = matrices_.try_emplace(s);
      if (inserted) it->second.m = Identity();
      double& slot = it->second.m[static_cast<size_t>(input.index)];
      // The identity's value until this element is stated (then the largest stated).
      const auto bit = static_cast<std::uint16_t>(1u << input.index);
      slot = (it->second.stated & bit) == 0 ? *v : std::max(slot, *v);
      it->second.stated |= bit;
      return;
    }
    case Role::kTouch:
      touch_.insert(s);
      return;
    case Role::kDimension: {
      std::optional<double> v = Number(object_term);
      if (!v || input.index < 0 || input.index >= 3) return;
      const std::string dt = object_term.is_literal() ? std::string(object_term.datatype) : "";
      auto& slot = dims_[s][static_cast<size_t>(input.index)];
      if (!slot || *v > slot->value || (*v == slot->value && dt > slot->datatype)) {
        slot = Length{*v, dt};
      }
      return;
    }
  }
}

std::vector<PerceptionReader::Perception> PerceptionReader::Perceptions() const {
  std::vector<Perception> out;
  out.reserve(object_of_.size());
  for (const auto& [d, object] : object_of_) {
    auto m = matrix_of_.find(d);
    auto t = start_of_.find(d);
    if (m == matrix_of_.end() || t == start_of_.end()) continue;
    auto mat = matrices_.find(m->second);
    if (mat == matrices_.end()) continue;
    out.push_back({d, object, t->second, mat->second.m, touch_.count(d) != 0});
  }
  return out;
}

std::unordered_map<std::uint64_t, Eigen::Vector3d> PerceptionReader::Dimensions(
    const ToSi& to_si) const {
  std::unordered_map<std::uint64_t, Eigen::Vector3d> out;
  out.reserve(dims_.size());
  for (const auto& [object, lengths] : dims_) {
    Eigen::Vector3d v = Eigen::Vector3d::Constant(std::nan(""));
    for (int axis = 0; axis < 3; ++axis) {
      const auto& l = lengths[static_cast<size_t>(axis)];
      if (!l) continue;
      std::optional<double> si = to_si ? to_si(l->value, l->datatype) : std::nullopt;
      v[axis] = si.value_or(l->value);
    }
    out.emplace(object, v);
  }
  return out;
}

}  // namespace somkb::som
