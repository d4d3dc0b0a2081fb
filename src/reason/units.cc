// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/units.h"

#include <utility>

namespace somkb::reason {

void UnitTable::Add(UnitInfo unit) {
  std::string key = unit.iri;
  units_[std::move(key)] = std::move(unit);
}

const UnitInfo* UnitTable::Find(std::string_view iri) const {
  auto it = units_.find(std::string(iri));
  return it == units_.end() ? nullptr : &it->second;
}

Result<const UnitInfo*> UnitTable::Lookup(std::string_view iri) const {
  const UnitInfo* unit = Find(iri);
  if (unit == nullptr) {
    return NotFoundError("unknown unit <" + std::string(iri) +
                         ">; use a unit IRI from ontology/units.ttl (e.g. " +
                         std::string(kQudtUnitNs) + "Meter)");
  }
  if (unit->multiplier == 0.0) {
    return InvalidArgumentError(
        "unit <" + unit->iri + "> has conversionMultiplier 0; fix its entry in ontology/units.ttl");
  }
  return unit;
}

Result<double> UnitTable::ToSi(double value, std::string_view unit) const {
  SOMKB_ASSIGN_OR_RETURN(const UnitInfo* u, Lookup(unit));
  return (value + u->offset) * u->multiplier;
}

Result<double> UnitTable::FromSi(double si_value, std::string_view unit) const {
  SOMKB_ASSIGN_OR_RETURN(const UnitInfo* u, Lookup(unit));
  return si_value / u->multiplier - u->offset;
}

Result<double> UnitTable::Convert(double value, std::string_view from, std::string_view to) const {
  SOMKB_ASSIGN_OR_RETURN(const UnitInfo* f, Lookup(from));
  SOMKB_ASSIGN_OR_RETURN(const UnitInfo* t, Lookup(to));
  if (!f->quantity_kind.empty() && !t->quantity_kind.empty() &&
      f->quantity_kind != t->quantity_kind) {
    return InvalidArgumentError("cannot convert <" + f->iri + "> (" + f->quantity_kind + ") to <" +
                                t->iri + "> (" + t->quantity_kind +
                                "): they measure different quantities");
  }
  return ((value + f->offset) * f->multiplier) / t->multiplier - t->offset;
}

}  // namespace somkb::reason
