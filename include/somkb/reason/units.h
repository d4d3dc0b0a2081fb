// SPDX-License-Identifier: BSD-3-Clause
//
// Units of measure with QUDT's IRIs (http://qudt.org/vocab/unit#Centimeter):
// a table of conversion factors to SI read from ontology/units.ttl, and the
// conversion rule QUDT defines: value_SI = (value + offset) * multiplier.
// Plain numbers (no unit datatype) are taken as SI.
//
// Thread safety: build once, then read from any thread.
#pragma once

#include <string>
#include <string_view>
#include <unordered_map>

#include "somkb/base/result.h"

namespace somkb::reason {

// The QUDT unit namespace (unit IRIs are this plus a local name).
inline constexpr std::string_view kQudtUnitNs = "http://qudt.org/vocab/unit#";

// One unit: its IRI, how to convert to SI and which quantity it measures.
struct UnitInfo {
  std::string iri;
  double multiplier = 1.0;    // qudt:conversionMultiplier
  double offset = 0.0;        // qudt:conversionOffset (temperatures)
  std::string quantity_kind;  // IRI of the quantity kind; empty when unknown
};

class UnitTable {
 public:
  // Adds or replaces a unit.
  void Add(UnitInfo unit);
  // The unit with that IRI, or nullptr.
  const UnitInfo* Find(std::string_view iri) const;
  size_t size() const { return units_.size(); }

  // value in unit `from` expressed in unit `to`. Errors when a unit is unknown
  // or the two measure different quantities (metres to kilograms).
  Result<double> Convert(double value, std::string_view from, std::string_view to) const;
  // value in `unit` expressed in SI, and back.
  Result<double> ToSi(double value, std::string_view unit) const;
  Result<double> FromSi(double si_value, std::string_view unit) const;

 private:
  Result<const UnitInfo*> Lookup(std::string_view iri) const;
  std::unordered_map<std::string, UnitInfo> units_;
};

}  // namespace somkb::reason
