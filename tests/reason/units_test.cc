// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/units.h"

#include <gtest/gtest.h>

namespace somkb::reason {
namespace {

UnitTable SmallTable() {
  UnitTable t;
  const std::string u(kQudtUnitNs);
  const std::string len = "http://qudt.org/vocab/quantity#Length";
  const std::string temp = "http://qudt.org/vocab/quantity#ThermodynamicTemperature";
  t.Add({u + "Meter", 1.0, 0.0, len});
  t.Add({u + "Centimeter", 0.01, 0.0, len});
  t.Add({u + "Foot", 0.3048, 0.0, len});
  t.Add({u + "Kelvin", 1.0, 0.0, temp});
  t.Add({u + "DegreeCelsius", 1.0, 273.15, temp});
  t.Add({u + "DegreeFahrenheit", 5.0 / 9.0, 459.67, temp});
  t.Add({u + "Kilogram", 1.0, 0.0, "http://qudt.org/vocab/quantity#Mass"});
  return t;
}

TEST(UnitsTest, ConvertsLengthAndTemperatureWithOffsets) {
  const UnitTable t = SmallTable();
  const std::string u(kQudtUnitNs);
  EXPECT_NEAR(*t.Convert(12, u + "Centimeter", u + "Foot"), 0.3937007874, 1e-9);
  EXPECT_NEAR(*t.ToSi(60, u + "Centimeter"), 0.6, 1e-12);
  EXPECT_NEAR(*t.Convert(20, u + "DegreeCelsius", u + "DegreeFahrenheit"), 68.0, 1e-9);
  EXPECT_NEAR(*t.Convert(32, u + "DegreeFahrenheit", u + "Kelvin"), 273.15, 1e-9);
  EXPECT_NEAR(*t.FromSi(0.3048, u + "Foot"), 1.0, 1e-12);
}

TEST(UnitsTest, RejectsUnknownUnitsAndMixedQuantities) {
  const UnitTable t = SmallTable();
  const std::string u(kQudtUnitNs);
  auto bad = t.Convert(1, u + "Meter", u + "Kilogram");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("different quantities"), std::string::npos);
  auto unknown = t.Convert(1, u + "Smoot", u + "Meter");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("Smoot"), std::string::npos);
}

}  // namespace
}  // namespace somkb::reason
