// SPDX-License-Identifier: BSD-3-Clause
//
// Place concepts (Laplace's rule of succession) and online place classification.
#include "somkb/cogmap/concepts.h"

#include <algorithm>
#include <sstream>

namespace somkb::cogmap {

void PlaceConcepts::AddPlace(const std::string& category, const std::set<std::string>& types) {
  ++places_[category];
  auto& counts = objects_[category];
  for (const std::string& t : types) ++counts[t];
}

void PlaceConcepts::AddStructure(const std::string& category, const StructureBins& bins) {
  const std::string group = StructureGroup(category);
  ++visits_[group];
  auto& counts = structure_[group];
  for (int f = 0; f < kStructureFeatures; ++f) ++counts[{f, bins[f]}];
}

double PlaceConcepts::StructureLikelihood(int feature, int bin, const std::string& category) const {
  return (StructureCount(feature, bin, category) + 1.0) /
         (StructureVisits(category) + static_cast<double>(StructureBinCount(feature)));
}

int PlaceConcepts::StructureVisits(const std::string& category) const {
  auto it = visits_.find(StructureGroup(category));
  return it == visits_.end() ? 0 : it->second;
}

int PlaceConcepts::StructureCount(int feature, int bin, const std::string& category) const {
  auto it = structure_.find(StructureGroup(category));
  if (it == structure_.end()) return 0;
  auto jt = it->second.find({feature, bin});
  return jt == it->second.end() ? 0 : jt->second;
}

double PlaceConcepts::Likelihood(const std::string& type, const std::string& category) const {
  return (Occurrences(type, category) + 1.0) / (Places(category) + 2.0);
}

std::vector<std::string> PlaceConcepts::Categories() const {
  std::vector<std::string> out;
  for (const auto& [c, n] : places_) out.push_back(c);
  return out;
}

int PlaceConcepts::Places(const std::string& category) const {
  auto it = places_.find(category);
  return it == places_.end() ? 0 : it->second;
}

int PlaceConcepts::Occurrences(const std::string& type, const std::string& category) const {
  auto it = objects_.find(category);
  if (it == objects_.end()) return 0;
  auto jt = it->second.find(type);
  return jt == it->second.end() ? 0 : jt->second;
}

std::string PlaceConcepts::Serialize() const {
  std::ostringstream out;
  out << "# somkb cogmap place concepts: places per category, places holding each type\n";
  for (const auto& [c, n] : places_) out << "PLACES " << c << ' ' << n << '\n';
  for (const auto& [c, types] : objects_) {
    for (const auto& [t, n] : types) out << "OBJECT " << c << ' ' << t << ' ' << n << '\n';
  }
  if (!visits_.empty()) {
    out << "# laser structure: visits per category, visits in each bin of each feature\n";
  }
  for (const auto& [c, n] : visits_) out << "VISITS " << c << ' ' << n << '\n';
  for (const auto& [c, bins] : structure_) {
    for (const auto& [fb, n] : bins) {
      out << "STRUCTURE " << c << ' ' << StructureFeatureName(fb.first) << ' ' << fb.second << ' '
          << n << '\n';
    }
  }
  return out.str();
}

Result<PlaceConcepts> PlaceConcepts::Parse(const std::string& text, const std::string& source) {
  PlaceConcepts concepts;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string kind, category, type;
    int n = -1;
    fields >> kind >> category;
    bool ok = false;
    if (kind == "PLACES") {
      ok = static_cast<bool>(fields >> n) && n >= 0;
      if (ok) concepts.places_[category] = n;
    } else if (kind == "OBJECT") {
      ok = static_cast<bool>(fields >> type >> n) && n >= 0;
      if (ok) concepts.objects_[category][type] = n;
    } else if (kind == "VISITS" || kind == "STRUCTURE") {
      if (category != StructureGroup(category)) {
        return InvalidArgumentError(source + ":" + std::to_string(line_no) + ": structure is " +
                                    "counted per group 'corridor' or 'room', not '" + category +
                                    "'; learn the concepts again");
      }
    }
    if (kind == "VISITS") {
      ok = static_cast<bool>(fields >> n) && n >= 0;
      if (ok) concepts.visits_[category] = n;
    } else if (kind == "STRUCTURE") {
      int bin = -1;
      ok = static_cast<bool>(fields >> type >> bin >> n) && n >= 0;
      const int feature = StructureFeatureFromName(type);
      if (ok && (feature < 0 || bin < 0 || bin >= StructureBinCount(feature))) {
        return InvalidArgumentError(
            source + ":" + std::to_string(line_no) + ": structure feature '" + type + "' bin " +
            std::to_string(bin) +
            " is not known (features: elongation, width, doors, bins 0..2); the file was written "
            "with other bins: learn the concepts again");
      }
      if (ok) concepts.structure_[category][{feature, bin}] = n;
    }
    std::string extra;
    if (!ok || (fields >> extra)) {
      return InvalidArgumentError(source + ":" + std::to_string(line_no) +
                                  ": expected 'PLACES <category> <n>', 'OBJECT <category> "
                                  "<type> <n>', 'VISITS <category> <n>' or 'STRUCTURE <category> "
                                  "<feature> <bin> <n>' with n >= 0; fix or delete the line");
    }
  }
  for (const auto& [c, bins] : concepts.structure_) {
    std::map<int, int> per_feature;
    for (const auto& [fb, n] : bins) per_feature[fb.first] += n;
    for (const auto& [f, n] : per_feature) {
      if (n > concepts.StructureVisits(c)) {
        return InvalidArgumentError(source + ": structure feature " + StructureFeatureName(f) +
                                    " counts " + std::to_string(n) + " visits of category " + c +
                                    " but the VISITS line says " +
                                    std::to_string(concepts.StructureVisits(c)) +
                                    "; it must be at least the sum over the bins");
      }
    }
  }
  for (const auto& [c, types] : concepts.objects_) {
    for (const auto& [t, n] : types) {
      if (n > concepts.Places(c)) {
        return InvalidArgumentError(source + ": type " + t + " occurs in " + std::to_string(n) +
                                    " places of category " + c + " but only " +
                                    std::to_string(concepts.Places(c)) +
                                    " were counted; the PLACES line must be at least as large");
      }
    }
  }
  return concepts;
}

PlaceClassifier::PlaceClassifier(const PlaceConcepts* concepts, ClassifierOptions options)
    : concepts_(concepts), options_(options) {
  Reset();
}

void PlaceClassifier::Reset() {
  object_beliefs_.clear();
  have_structure_ = false;
  seen_.clear();
  const std::vector<std::string> categories = concepts_->Categories();
  int total = 0;
  for (const std::string& c : categories) total += concepts_->Places(c);
  for (const std::string& c : categories) {
    object_beliefs_[c] =
        options_.prior_from_counts
            ? (concepts_->Places(c) + 1.0) / (total + static_cast<double>(categories.size()))
            : 1.0 / categories.size();
  }
  beliefs_ = object_beliefs_;
}

void PlaceClassifier::Observe(const std::string& type, double existence) {
  if (object_beliefs_.empty() || !seen_.insert(type).second) return;
  double evidence = 0;  // P(o)
  std::map<std::string, double> posterior;
  for (const auto& [c, prior] : object_beliefs_) {
    posterior[c] = concepts_->Likelihood(type, c) * prior;
    evidence += posterior[c];
  }
  const double e = std::clamp(existence, 0.0, 1.0);
  for (auto& [c, belief] : object_beliefs_) {
    belief = e * posterior[c] / evidence + (1 - e) * belief;
  }
  Combine();
}

void PlaceClassifier::SetStructure(const StructureBins& bins) {
  if (!options_.use_structure || !concepts_->has_structure()) return;
  structure_ = bins;
  have_structure_ = true;
  Combine();
}

void PlaceClassifier::Combine() {
  beliefs_ = object_beliefs_;
  if (!have_structure_) return;
  double total = 0;
  for (auto& [c, b] : beliefs_) {
    for (int f = 0; f < kStructureFeatures; ++f) {
      b *= concepts_->StructureLikelihood(f, structure_[f], c);
    }
    total += b;
  }
  if (total <= 0) return;
  for (auto& [c, b] : beliefs_) b /= total;
}

PlaceClassifier::Decision PlaceClassifier::Decide() const { return DecideOn(beliefs_); }

PlaceClassifier::Decision PlaceClassifier::DecideObjectsOnly() const {
  return DecideOn(object_beliefs_);
}

PlaceClassifier::Decision PlaceClassifier::DecideOn(
    const std::map<std::string, double>& beliefs) const {
  Decision d;
  double second = 0;
  for (const auto& [c, b] : beliefs) {
    if (b > d.belief) {
      second = d.belief;
      d.belief = b;
      d.category = c;
    } else if (b > second) {
      second = b;
    }
  }
  d.margin = d.belief - second;
  if (!beliefs.empty()) {
    const double threshold = options_.threshold_over_prior / beliefs.size();
    d.decided = d.belief >= threshold && d.margin >= options_.distinctiveness;
  }
  return d;
}

}  // namespace somkb::cogmap
