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
    }
    std::string extra;
    if (!ok || (fields >> extra)) {
      return InvalidArgumentError(source + ":" + std::to_string(line_no) +
                                  ": expected 'PLACES <category> <n>' or 'OBJECT <category> "
                                  "<type> <n>' with n >= 0; fix or delete the line");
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
  beliefs_.clear();
  seen_.clear();
  const std::vector<std::string> categories = concepts_->Categories();
  int total = 0;
  for (const std::string& c : categories) total += concepts_->Places(c);
  for (const std::string& c : categories) {
    beliefs_[c] = options_.prior_from_counts ? (concepts_->Places(c) + 1.0) /
                                                   (total + static_cast<double>(categories.size()))
                                             : 1.0 / categories.size();
  }
}

void PlaceClassifier::Observe(const std::string& type, double existence) {
  if (beliefs_.empty() || !seen_.insert(type).second) return;
  double evidence = 0;  // P(o)
  std::map<std::string, double> posterior;
  for (const auto& [c, prior] : beliefs_) {
    posterior[c] = concepts_->Likelihood(type, c) * prior;
    evidence += posterior[c];
  }
  const double e = std::clamp(existence, 0.0, 1.0);
  for (auto& [c, belief] : beliefs_) belief = e * posterior[c] / evidence + (1 - e) * belief;
}

PlaceClassifier::Decision PlaceClassifier::Decide() const {
  Decision d;
  double second = 0;
  for (const auto& [c, b] : beliefs_) {
    if (b > d.belief) {
      second = d.belief;
      d.belief = b;
      d.category = c;
    } else if (b > second) {
      second = b;
    }
  }
  d.margin = d.belief - second;
  if (!beliefs_.empty()) {
    const double threshold = options_.threshold_over_prior / beliefs_.size();
    d.decided = d.belief >= threshold && d.margin >= options_.distinctiveness;
  }
  return d;
}

}  // namespace somkb::cogmap
