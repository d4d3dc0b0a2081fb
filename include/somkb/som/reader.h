// SPDX-License-Identifier: BSD-3-Clause
//
// som::PerceptionReader: decodes what som::Writer (and KnowRob's own maps)
// write back into perceptions (perception -> object, pose, time, class) and
// object dimensions. It is fed statements by predicate, so a store can scan
// exactly the predicates in Inputs() (one range scan each) and keep its own
// term ids; reason's derived state is built this way.
//
// Thread safety: one thread feeds a reader; the results are plain values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "somkb/store/term.h"

namespace somkb::som {

class PerceptionReader {
 public:
  // What a fed statement means to the reader.
  enum class Role {
    kObjectActedOn,  // perception -> object
    kEventOccursAt,  // perception -> matrix
    kStartTime,      // perception -> TimePoint IRI or numeric literal
    kMatrixElement,  // matrix -> number; index = 0..15, row-major
    kTouch,          // perception rdf:type TouchPerception
    kDimension,      // object -> length; index = 0 depth (x), 1 width (y), 2 height (z)
  };
  struct Input {
    std::string_view predicate;
    Role role;
    int index = 0;
    std::string_view object;  // non-empty: only statements with this IRI as object
  };
  // Every predicate the reader needs, with its role.
  static std::span<const Input> Inputs();

  // Feeds one statement matching `input` (in any order: a value stated twice
  // for one subject keeps the largest): s and o are the caller's ids of the
  // subject and object (any stable id per term), object_term its content.
  void Add(const Input& input,
           std::uint64_t s,
           std::uint64_t o,
           const store::TermView& object_term);

  struct Perception {
    std::uint64_t perception = 0;
    std::uint64_t object = 0;
    double time = 0;                // seconds
    std::array<double, 16> pose{};  // row-major; elements not stated are the identity's
    bool touch = false;             // a TouchPerception (a trajectory point), not an object's
  };
  // The complete perceptions (object, matrix and time all known), in no order.
  std::vector<Perception> Perceptions() const;

  // Converts a value with a unit datatype to SI; nullopt = not a unit it knows.
  using ToSi = std::function<std::optional<double>(double value, std::string_view datatype)>;
  // Object -> (depth, width, height) in metres; NaN for an axis not stated.
  std::unordered_map<std::uint64_t, Eigen::Vector3d> Dimensions(const ToSi& to_si) const;

 private:
  struct Length {
    double value;
    std::string datatype;
  };
  std::unordered_map<std::uint64_t, std::uint64_t> object_of_, matrix_of_;
  std::unordered_map<std::uint64_t, double> start_of_;
  struct Matrix {
    std::array<double, 16> m;
    std::uint16_t stated = 0;  // bit i: element i was stated
  };
  std::unordered_map<std::uint64_t, Matrix> matrices_;
  std::unordered_set<std::uint64_t> touch_;
  std::unordered_map<std::uint64_t, std::array<std::optional<Length>, 3>> dims_;
};

}  // namespace somkb::som
