// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/mapping/articulation_kb.h"

#include <charconv>
#include <string>
#include <vector>

#include "somkb/engine/builtin.h"
#include "somkb/engine/engine.h"
#include "somkb/mapping/articulation.h"
#include "somkb/reason/extension.h"

namespace somkb::mapping {
namespace {

// The rules gather each trajectory point's TouchPerception (time, pose) in
// Prolog, where rdf_has already resolves the encoding; the learner runs in C++.
constexpr const char* kRules = R"PL(
somkb_trajectory_samples(Obj, Samples) :-
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#openingTrajectory', Traj),
    findall([Time, Pose],
            ( rdf_has(Traj, 'http://knowrob.org/kb/knowrob.owl#pointOnTrajectory', P),
              rdf_has(Perc, 'http://knowrob.org/kb/knowrob.owl#objectActedOn', P),
              rdfs_individual_of(Perc, 'http://knowrob.org/kb/knowrob.owl#TouchPerception'),
              rdf_has(Perc, 'http://knowrob.org/kb/knowrob.owl#startTime', T0),
              strip_literal_type(T0, Time),
              current_object_pose(P, Pose)
            ),
            Samples),
    Samples \== [].

articulation_model(Obj, Model) :-
    somkb_trajectory_samples(Obj, Samples),
    somkb_learn_articulation(Samples, Model).

opening_pose(Obj, Q, Pose) :-
    somkb_trajectory_samples(Obj, Samples),
    somkb_articulation_pose(Samples, Q, Pose).
)PL";

// Seconds of a startTime: a number, a numeric atom, or a timepoint_<secs> IRI.
bool TimeOf(engine::TermRef t, double* out) {
  if (t.IsNumber()) {
    *out = t.NumberValue();
    return true;
  }
  if (!t.IsAtom()) return false;
  std::string_view s = t.AtomText();
  const auto at = s.rfind("timepoint_");
  if (at != std::string_view::npos) s.remove_prefix(at + 10);
  const std::string text(s);
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0';
}

std::vector<engine::TermRef> ListItems(engine::CallContext& ctx, engine::TermRef list) {
  std::vector<engine::TermRef> items;
  while (list.IsListCell()) {
    items.push_back(list.Arg(0));
    list = list.Arg(1);
  }
  if (!list.IsNil()) ctx.ThrowTypeError("list", list);
  return items;
}

// Samples [[Time, Pose16], ...] -> the learnt model; Prolog errors name the culprit.
ArticulationModel Learn(engine::CallContext& ctx, engine::TermRef samples) {
  std::vector<TrajectorySample> out;
  for (engine::TermRef item : ListItems(ctx, samples)) {
    const auto pair = ListItems(ctx, item);
    if (pair.size() != 2) ctx.ThrowDomainError("[time, pose]", item);
    TrajectorySample s;
    if (!TimeOf(pair[0], &s.timestamp)) ctx.ThrowDomainError("time_in_seconds", pair[0]);
    const auto m = ListItems(ctx, pair[1]);
    if (m.size() != 16) ctx.ThrowDomainError("row_major_4x4", pair[1]);
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) {
      if (!m[i].IsNumber()) ctx.ThrowTypeError("number", m[i]);
      M(i / 4, i % 4) = m[i].NumberValue();
    }
    s.position = M.block<3, 1>(0, 3);
    s.orientation = Eigen::Quaterniond(Eigen::Matrix3d(M.block<3, 3>(0, 0))).normalized();
    out.push_back(s);
  }
  auto model = LearnArticulation(std::move(out));
  if (!model.ok()) ctx.ThrowResourceError(model.status().message());
  return *model;
}

engine::TermRef Vec(engine::CallContext& ctx, const Eigen::Vector3d& v) {
  const engine::TermRef xs[3] = {ctx.MakeFloat(v.x()), ctx.MakeFloat(v.y()), ctx.MakeFloat(v.z())};
  return ctx.MakeList(xs);
}

// somkb_learn_articulation(+Samples, -Model)
bool LearnModel(engine::CallContext& ctx) {
  const ArticulationModel m = Learn(ctx, ctx.Arg(0));
  engine::TermRef model;
  if (m.type == JointModelType::kPrismatic) {
    const engine::TermRef args[3] = {Vec(ctx, m.axis), ctx.MakeFloat(m.lower),
                                     ctx.MakeFloat(m.upper)};
    model = ctx.MakeCompound("prismatic", args);
  } else if (m.type == JointModelType::kRevolute) {
    const engine::TermRef args[4] = {Vec(ctx, m.axis), Vec(ctx, m.origin), ctx.MakeFloat(m.lower),
                                     ctx.MakeFloat(m.upper)};
    model = ctx.MakeCompound("revolute", args);
  } else {
    model = ctx.MakeAtom("rigid");
  }
  return ctx.UnifyArg(1, model);
}

// somkb_articulation_pose(+Samples, +Q, -Pose)
bool PoseAt(engine::CallContext& ctx) {
  const engine::TermRef q = ctx.Arg(1);
  if (q.IsVar()) ctx.ThrowInstantiationError();
  if (!q.IsNumber()) ctx.ThrowTypeError("number", q);
  const ArticulationModel m = Learn(ctx, ctx.Arg(0));
  const Eigen::Matrix4d M = m.PoseAt(q.NumberValue()).matrix();
  std::vector<engine::TermRef> xs;
  for (int i = 0; i < 16; ++i) xs.push_back(ctx.MakeFloat(M(i / 4, i % 4)));
  return ctx.UnifyArg(2, ctx.MakeList(xs));
}

}  // namespace

Status RegisterArticulationExtension() {
  for (const auto& name : reason::RegisteredExtensions())
    if (name == "articulation") return Status::Ok();
  reason::Extension e;
  e.name = "articulation";
  e.register_builtins = [](engine::Engine& engine) {
    engine.RegisterDet("somkb_learn_articulation", 2, LearnModel);
    engine.RegisterDet("somkb_articulation_pose", 3, PoseAt);
    return Status::Ok();
  };
  e.rule_files = {{"articulation.pl", kRules}};
  Status st = reason::RegisterExtension(std::move(e));
  // Another thread may have registered it between the check and here.
  if (st.code() == StatusCode::kAlreadyExists) return Status::Ok();
  return st;
}

}  // namespace somkb::mapping
