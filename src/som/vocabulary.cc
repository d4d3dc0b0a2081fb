// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/som/vocabulary.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace somkb::som::vocab {

std::string FormatSeconds(double seconds) {
  char buf[64];
  if (std::floor(seconds) == seconds && std::abs(seconds) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", seconds);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.17g", seconds);
  for (int prec = 1; prec <= 17; ++prec) {
    char tmp[64];
    std::snprintf(tmp, sizeof tmp, "%.*g", prec, seconds);
    if (std::strtod(tmp, nullptr) == seconds) return tmp;
  }
  return buf;
}

std::string TimePointIri(double seconds) {
  return std::string(kKnowrob) + "timepoint_" + FormatSeconds(seconds);
}

std::optional<double> SecondsOfTimePoint(std::string_view iri) {
  const size_t pos = iri.rfind("timepoint_");
  if (pos == std::string_view::npos) return std::nullopt;
  std::string_view digits = iri.substr(pos + 10);
  double value = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return value;
}

std::string_view LocalName(std::string_view iri) {
  const size_t cut = iri.find_last_of("#/");
  return cut == std::string_view::npos ? iri : iri.substr(cut + 1);
}

}  // namespace somkb::som::vocab
