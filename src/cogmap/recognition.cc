// SPDX-License-Identifier: BSD-3-Clause
//
// Place recognition by graph matching (a maximum clique of mutually
// consistent node pairs) and the map update after a visit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "somkb/cogmap/concepts.h"

namespace somkb::cogmap {
namespace {

// Candidate pairs beyond this are dropped (the consistency graph is a bitset
// per candidate); a place has far fewer objects of one type than this.
constexpr size_t kMaxCandidates = 64;

struct PairGeometry {
  double distance;
  double distance_var;
  double dz;
  double dz_var;
};

PairGeometry Geometry(const ObjectNode& p, const ObjectNode& q) {
  const Eigen::Vector3d delta = q.position - p.position;
  const double d = delta.norm();
  const Eigen::Matrix3d P = p.covariance + q.covariance;
  PairGeometry g;
  g.distance = d;
  g.distance_var = d > 1e-9 ? delta.dot(P * delta) / (d * d) : P.trace() / 3;
  g.dz = delta.z();
  g.dz_var = P(2, 2);
  return g;
}

bool Agree(double a, double var_a, double b, double var_b, const MatchOptions& o) {
  const double sigma = std::sqrt(var_a + var_b + 2 * o.relation_floor * o.relation_floor);
  return std::abs(a - b) <= o.gate_sigma * sigma;
}

// Largest clique of `adj` (bit j of adj[i]: candidates i and j are consistent).
void MaxClique(const std::vector<uint64_t>& adj,
               uint64_t clique,
               uint64_t candidates,
               uint64_t* best) {
  if (candidates == 0) {
    if (std::popcount(clique) > std::popcount(*best)) *best = clique;
    return;
  }
  while (candidates != 0) {
    if (std::popcount(clique) + std::popcount(candidates) <= std::popcount(*best)) return;
    const int v = std::countr_zero(candidates);
    candidates &= ~(uint64_t{1} << v);
    MaxClique(adj, clique | (uint64_t{1} << v), candidates & adj[v], best);
  }
  if (std::popcount(clique) > std::popcount(*best)) *best = clique;
}

// Planar rigid transform (R, t) that best maps the observed xy positions of
// the pairs onto the known ones (Kabsch); identity below two pairs.
void FitPlanar(const Place& observed,
               const Place& known,
               const std::vector<std::pair<int, int>>& pairs,
               Eigen::Matrix2d* R,
               Eigen::Vector2d* t) {
  R->setIdentity();
  t->setZero();
  if (pairs.size() < 2) return;
  Eigen::Vector2d mo = Eigen::Vector2d::Zero(), mk = Eigen::Vector2d::Zero();
  for (const auto& [i, j] : pairs) {
    mo += observed.objects[i].position.head<2>();
    mk += known.objects[j].position.head<2>();
  }
  mo /= pairs.size();
  mk /= pairs.size();
  double sxx = 0, sxy = 0;  // sums of dot and cross products
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector2d a = observed.objects[i].position.head<2>() - mo;
    const Eigen::Vector2d b = known.objects[j].position.head<2>() - mk;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  const double angle = std::atan2(sxy, sxx);
  *R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  *t = mk - *R * mo;
}

}  // namespace

PlaceMatch MatchPlaces(const Place& observed, const Place& known, const MatchOptions& options) {
  PlaceMatch m;
  m.place = known.id;
  std::vector<std::pair<int, int>> cand;
  for (size_t i = 0; i < observed.objects.size(); ++i) {
    for (size_t j = 0; j < known.objects.size(); ++j) {
      if (observed.objects[i].type == known.objects[j].type && cand.size() < kMaxCandidates) {
        cand.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  std::vector<uint64_t> adj(cand.size(), 0);
  for (size_t u = 0; u < cand.size(); ++u) {
    for (size_t v = u + 1; v < cand.size(); ++v) {
      const auto [i1, j1] = cand[u];
      const auto [i2, j2] = cand[v];
      if (i1 == i2 || j1 == j2) continue;
      const PairGeometry go = Geometry(observed.objects[i1], observed.objects[i2]);
      const PairGeometry gk = Geometry(known.objects[j1], known.objects[j2]);
      if (Agree(go.distance, go.distance_var, gk.distance, gk.distance_var, options) &&
          Agree(go.dz, go.dz_var, gk.dz, gk.dz_var, options)) {
        adj[u] |= uint64_t{1} << v;
        adj[v] |= uint64_t{1} << u;
      }
    }
  }
  uint64_t best = 0;
  const uint64_t all = cand.size() == 64 ? ~uint64_t{0} : (uint64_t{1} << cand.size()) - 1;
  MaxClique(adj, 0, all, &best);
  for (size_t u = 0; u < cand.size(); ++u) {
    if (best & (uint64_t{1} << u)) m.pairs.push_back(cand[u]);
  }
  // Distances cannot tell a layout from its mirror image: fit the clique
  // rigidly and drop the worst pair while it is off by more than the gate.
  while (m.pairs.size() >= 3) {
    Eigen::Matrix2d R;
    Eigen::Vector2d t;
    FitPlanar(observed, known, m.pairs, &R, &t);
    size_t worst = 0;
    double worst_ratio = 0;
    for (size_t k = 0; k < m.pairs.size(); ++k) {
      const ObjectNode& o = observed.objects[m.pairs[k].first];
      const ObjectNode& q = known.objects[m.pairs[k].second];
      const Eigen::Vector2d r = R * o.position.head<2>() + t - q.position.head<2>();
      const Eigen::Matrix2d P = R * o.covariance.topLeftCorner<2, 2>() * R.transpose() +
                                q.covariance.topLeftCorner<2, 2>();
      const double sigma =
          std::sqrt(0.5 * P.trace() + 2 * options.relation_floor * options.relation_floor);
      const double ratio = r.norm() / sigma;
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = k;
      }
    }
    if (worst_ratio <= options.gate_sigma) break;
    m.pairs.erase(m.pairs.begin() + worst);
  }
  if (m.pairs.size() >= 2) {
    Eigen::Matrix2d R;
    Eigen::Vector2d t;
    FitPlanar(observed, known, m.pairs, &R, &t);
    m.frame_offset = t.norm();
    m.frame_rotation = std::atan2(R(1, 0), R(0, 0));
  }
  m.matches = static_cast<int>(m.pairs.size());
  const size_t n = std::max(observed.objects.size(), known.objects.size());
  m.score = n == 0 ? 0.0 : static_cast<double>(m.matches) / n;
  m.anchored = m.matches >= options.min_matches &&
               m.frame_offset <= options.gate_sigma * options.frame_sigma_xy &&
               std::abs(m.frame_rotation) <= options.gate_sigma * options.frame_sigma_theta;
  m.evidence = m.score + (m.anchored ? options.anchor_bonus : 0.0);
  return m;
}

Recognition RecognisePlace(const Place& observed,
                           const std::vector<Place>& places,
                           const std::string& category,
                           const MatchOptions& options,
                           int exclude) {
  Recognition r;
  for (const Place& p : places) {
    if (p.id == exclude || (!category.empty() && p.category != category)) continue;
    r.candidates.push_back(MatchPlaces(observed, p, options));
  }
  std::stable_sort(
      r.candidates.begin(), r.candidates.end(),
      [](const PlaceMatch& a, const PlaceMatch& b) { return a.evidence > b.evidence; });
  if (r.candidates.empty()) return r;
  r.best = r.candidates[0];
  r.margin = r.best.evidence - (r.candidates.size() > 1 ? r.candidates[1].evidence : 0.0);
  r.recognised = r.best.matches >= options.min_matches && r.best.evidence >= options.threshold &&
                 r.margin >= options.distinctiveness;
  return r;
}

void FuseObservation(ObjectNode& node,
                     const Eigen::Vector3d& position,
                     const Eigen::Matrix3d& covariance,
                     double existence,
                     double reinforce) {
  const Eigen::Matrix3d I1 = node.covariance.inverse();
  const Eigen::Matrix3d I2 = covariance.inverse();
  node.covariance = (I1 + I2).inverse();
  node.position = node.covariance * (I1 * node.position + I2 * position);
  node.existence += reinforce * existence * (1 - node.existence);
  ++node.observations;
}

UpdateStats UpdatePlace(Place& known,
                        const Place& observed,
                        const PlaceMatch& match,
                        const UpdateOptions& options,
                        int* next_object_id,
                        const std::vector<bool>* expected) {
  Eigen::Matrix2d R;
  Eigen::Vector2d t;
  FitPlanar(observed, known, match.pairs, &R, &t);
  Eigen::Matrix3d R3 = Eigen::Matrix3d::Identity();
  R3.topLeftCorner<2, 2>() = R;
  auto to_known = [&](const ObjectNode& o, Eigen::Vector3d* p, Eigen::Matrix3d* P) {
    *p = R3 * o.position;
    p->head<2>() += t;
    *P = R3 * o.covariance * R3.transpose();
  };

  UpdateStats stats;
  std::vector<bool> known_seen(known.objects.size(), false);
  std::vector<bool> observed_used(observed.objects.size(), false);
  for (const auto& [i, j] : match.pairs) {
    Eigen::Vector3d p;
    Eigen::Matrix3d P;
    to_known(observed.objects[i], &p, &P);
    FuseObservation(known.objects[j], p, P, observed.objects[i].existence, options.reinforce);
    known_seen[j] = true;
    observed_used[i] = true;
    ++stats.reinforced;
  }
  std::vector<ObjectNode> kept;
  for (size_t j = 0; j < known.objects.size(); ++j) {
    ObjectNode& node = known.objects[j];
    if (!known_seen[j] && (expected == nullptr || (*expected)[j])) {
      ++stats.decayed;
      node.existence = options.remove_unseen ? 0.0 : node.existence * options.decay;
    }
    if (node.existence < options.prune_below) {
      ++stats.pruned;
      continue;
    }
    kept.push_back(node);
  }
  for (size_t i = 0; i < observed.objects.size(); ++i) {
    if (observed_used[i]) continue;
    ObjectNode node = observed.objects[i];
    to_known(observed.objects[i], &node.position, &node.covariance);
    node.id = (*next_object_id)++;
    kept.push_back(node);
    ++stats.added;
  }
  known.objects = std::move(kept);
  ++known.visits;
  known.RebuildRelations();
  return stats;
}

}  // namespace somkb::cogmap
