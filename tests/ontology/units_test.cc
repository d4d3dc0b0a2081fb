// SPDX-License-Identifier: BSD-3-Clause
//
// ontology/units.ttl is complete: every unit has exactly one multiplier and one
// offset to the SI unit of its quantity kind, every quantity kind names an SI
// unit with factor 1, and conversions through the table give the textbook
// values. Also: every unit IRI KnowRob's files and our demo kitchen type
// literals with is in the table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include "ontology/rdf_graph.h"

namespace somkb::ontology_test {
namespace {

constexpr const char* kQudt = "http://qudt.org/schema/qudt#";
constexpr const char* kUnit = "http://qudt.org/vocab/unit#";
constexpr const char* kQuantity = "http://qudt.org/vocab/quantity#";
constexpr const char* kSiUnit = "http://somkb.org/ontology#siUnit";
constexpr const char* kGraph = "http://somkb.org/graph/T";

struct UnitRow {
  double multiplier = 0;
  double offset = 0;
  std::string kind;
};

class UnitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    graphs_.Load(SourcePath("ontology/units.ttl"), kGraph);
    const std::string unit_class = std::string(kQudt) + "Unit";
    for (const auto& cls : graphs_.Subjects(kSubClassOf, unit_class, kGraph)) {
      for (const auto& u : graphs_.Subjects(kRdfType, cls, kGraph)) units_.insert(u);
    }
  }

  // The row of `local` (fails the test when the unit is not in the table).
  UnitRow Row(const std::string& local) {
    UnitRow row;
    const std::string u = kUnit + local;
    const auto m = graphs_.Objects(u, std::string(kQudt) + "conversionMultiplier", kGraph);
    const auto o = graphs_.Objects(u, std::string(kQudt) + "conversionOffset", kGraph);
    const auto k = graphs_.ObjectIris(u, std::string(kQudt) + "quantityKind", kGraph);
    EXPECT_EQ(m.size(), 1u) << local;
    EXPECT_EQ(o.size(), 1u) << local;
    EXPECT_EQ(k.size(), 1u) << local;
    if (m.size() == 1 && m[0].AsDouble()) row.multiplier = *m[0].AsDouble();
    if (o.size() == 1 && o[0].AsDouble()) row.offset = *o[0].AsDouble();
    if (k.size() == 1) row.kind = *k.begin();
    return row;
  }

  // value in `from` -> value in `to`, through SI, as QUDT defines the factors.
  double Convert(double v, const std::string& from, const std::string& to) {
    const UnitRow a = Row(from), b = Row(to);
    EXPECT_EQ(a.kind, b.kind) << from << " and " << to << " measure different quantities";
    const double si = (v + a.offset) * a.multiplier;
    return si / b.multiplier - b.offset;
  }

  RdfGraphs graphs_;
  std::set<std::string> units_;
};

TEST_F(UnitsTest, EveryUnitHasOneFactorToAnSiUnitOfItsKind) {
  ASSERT_GE(units_.size(), 60u);
  std::map<std::string, int> per_kind;
  for (const auto& u : units_) {
    const UnitRow row = Row(u.substr(std::string(kUnit).size()));
    EXPECT_GT(row.multiplier, 0) << u;
    ASSERT_FALSE(row.kind.empty()) << u;
    ++per_kind[row.kind];
    const auto si = graphs_.ObjectIris(row.kind, kSiUnit, kGraph);
    ASSERT_EQ(si.size(), 1u) << row.kind << " names no SI unit";
    const UnitRow si_row = Row(si.begin()->substr(std::string(kUnit).size()));
    EXPECT_EQ(si_row.multiplier, 1.0) << *si.begin();
    EXPECT_EQ(si_row.offset, 0.0) << *si.begin();
    EXPECT_EQ(si_row.kind, row.kind) << *si.begin();
    EXPECT_FALSE(graphs_.Objects(u, kLabel, kGraph).empty()) << u;
    EXPECT_EQ(graphs_.Objects(u, std::string(kQudt) + "symbol", kGraph).size(), 1u) << u;
  }
  for (const char* kind :
       {"Length", "Area", "Volume", "PlaneAngle", "Mass", "Time", "ThermodynamicTemperature"}) {
    EXPECT_GE(per_kind[std::string(kQuantity) + kind], 4) << kind;
  }
}

TEST_F(UnitsTest, ConversionsGiveTextbookValues) {
  const struct {
    double value;
    const char* from;
    const char* to;
    double expected;
  } cases[] = {
      {12, "Centimeter", "Foot", 0.3937007874},
      {60, "Centimeter", "Inch", 23.622047244},
      {1, "Mile", "Kilometer", 1.609344},
      {1, "Yard", "Foot", 3.0},
      {1, "SquareFoot", "SquareInch", 144.0},
      {1, "Hectare", "SquareMeter", 10000.0},
      {1, "Liter", "CubicCentimeter", 1000.0},
      {1, "GallonUS", "Liter", 3.785411784},
      {1, "CubicFoot", "Liter", 28.316846592},
      {90, "DegreeAngle", "Radian", std::numbers::pi / 2},
      {1, "Revolution", "DegreeAngle", 360.0},
      {60, "ArcMinute", "DegreeAngle", 1.0},
      {1, "PoundMass", "Gram", 453.59237},
      {16, "OunceMass", "PoundMass", 1.0},
      {2, "Hour", "SecondTime", 7200.0},
      {1, "Day", "MinuteTime", 1440.0},
      {1500, "MilliSecond", "SecondTime", 1.5},
      // Temperature scales need the offsets.
      {20, "DegreeCelsius", "DegreeFahrenheit", 68.0},
      {-40, "DegreeFahrenheit", "DegreeCelsius", -40.0},
      {0, "DegreeCelsius", "Kelvin", 273.15},
      {491.67, "DegreeRankine", "DegreeCelsius", 0.0},
      {212, "DegreeFahrenheit", "Kelvin", 373.15},
  };
  for (const auto& c : cases) {
    EXPECT_NEAR(Convert(c.value, c.from, c.to), c.expected,
                1e-8 * std::max(1.0, std::abs(c.expected)))
        << c.value << " " << c.from << " in " << c.to;
  }
}

TEST_F(UnitsTest, AliasesCarryTheSameFactors) {
  const std::pair<const char*, const char*> aliases[] = {
      {"Degree", "DegreeAngle"}, {"Second", "SecondTime"}, {"Minute", "MinuteTime"},
      {"Pound", "PoundMass"},    {"Ounce", "OunceMass"},   {"Milliliter", "MilliLiter"}};
  for (const auto& [alias, unit] : aliases) {
    const UnitRow a = Row(alias), b = Row(unit);
    EXPECT_EQ(a.multiplier, b.multiplier) << alias;
    EXPECT_EQ(a.offset, b.offset) << alias;
    EXPECT_EQ(a.kind, b.kind) << alias;
  }
}

TEST_F(UnitsTest, UnitsAreDatatypesAsKnowrobUnitsSays) {
  EXPECT_TRUE(graphs_.Has(std::string(kQudt) + "Unit", kSubClassOf,
                          "http://www.w3.org/2000/01/rdf-schema#Datatype"));
}

// Collects the datatype IRIs in the unit namespace used by literals of a file.
std::set<std::string> UnitDatatypesIn(const std::filesystem::path& file) {
  RdfGraphs g;
  g.Load(file, "urn:test:file");
  std::set<std::string> out;
  g.snapshot().Scan({}, [&](const store::Quad& q) {
    const auto o = g.snapshot().Get(q.o);
    if (o.is_literal() && o.datatype.rfind(kUnit, 0) == 0) out.insert(std::string(o.datatype));
    return true;
  });
  return out;
}

TEST_F(UnitsTest, CoversTheUnitsOurDemoKitchenUses) {
  const auto used = UnitDatatypesIn(SourcePath("data/kitchen.ttl"));
  EXPECT_EQ(used.size(), 2u);  // Centimeter and Millimeter on the fridge door
  for (const auto& u : used) EXPECT_TRUE(units_.count(u)) << u;
}

TEST_F(UnitsTest, CoversTheUnitsKnowrobUnitsUses) {
  const auto owl = SharedKnowrob("knowrob_units.owl");
  if (!std::filesystem::exists(owl)) GTEST_SKIP() << owl << " is absent (../shared not mounted)";
  const auto used = UnitDatatypesIn(owl);
  EXPECT_FALSE(used.empty());
  for (const auto& u : used) EXPECT_TRUE(units_.count(u)) << u;
}

}  // namespace
}  // namespace somkb::ontology_test
