% SPDX-License-Identifier: BSD-3-Clause
%
% Qualitative spatial relations, KnowRob's comp_spatial names. The geometry
% is computed in C++ (somkb_spatial/5, see include/somkb/reason/spatial.h
% for the semantics and tolerances of each relation) from the perception of
% each object valid at the evaluated time, through a spatial index.
%
% holds(Rel, T) uses the query's semantics (AskOptions::semantics: exact
% oriented boxes by default); holds_aabb/2 and holds_oriented/2 choose one
% explicitly. T is seconds, a TimePoint IRI (timepoint_<seconds>) or now.

holds(Rel) :-
    somkb_now(T),
    holds(Rel, T).

holds(Rel, T) :-
    somkb_relation_args(Rel, Name, A, B),
    somkb_spatial(Name, A, B, T, default).

holds_oriented(Rel, T) :-
    somkb_relation_args(Rel, Name, A, B),
    somkb_spatial(Name, A, B, T, oriented).

holds_aabb(Rel, T) :-
    somkb_relation_args(Rel, Name, A, B),
    somkb_spatial(Name, A, B, T, aabb).

somkb_relation_args(Rel, Name, A, B) :-
    (   var(Rel)
    ->  throw(error(instantiation_error, holds/2))
    ;   true
    ),
    Rel =.. [Name, A, B].

% The relations at the query's time, as KnowRob's wrappers.
in_ContGeneric(Inner, Outer) :- holds(in_ContGeneric(Inner, Outer)).
on_Physical(Top, Bottom) :- holds(on_Physical(Top, Bottom)).
comp_above_of(Top, Bottom) :- holds(comp_above_of(Top, Bottom)).
comp_below_of(Bottom, Top) :- holds(comp_below_of(Bottom, Top)).
comp_toTheLeftOf(Left, Right) :- holds(comp_toTheLeftOf(Left, Right)).
comp_toTheRightOf(Right, Left) :- holds(comp_toTheRightOf(Right, Left)).
comp_toTheSideOf(A, B) :- holds(comp_toTheSideOf(A, B)).
comp_inFrontOf(Front, Back) :- holds(comp_inFrontOf(Front, Back)).
comp_inCenterOf(Inner, Outer) :- holds(comp_inCenterOf(Inner, Outer)).

% Computable properties when the KB declares none itself (the mapping of
% KnowRob's comp_spatial.owl).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#in-ContGeneric', in_ContGeneric).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#on-Physical', on_Physical).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#aboveOf', comp_above_of).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#belowOf', comp_below_of).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#toTheLeftOf', comp_toTheLeftOf).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#toTheRightOf', comp_toTheRightOf).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#toTheSideOf', comp_toTheSideOf).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#inFrontOf-Generally', comp_inFrontOf).
somkb_default_computable('http://knowrob.org/kb/knowrob.owl#inCenterOf', comp_inCenterOf).

%% current_object_pose(+Obj, -Pose) is semidet.
%
% Pose (16 numbers, row-major) of Obj's perception valid at the query's time.
current_object_pose(Obj, Pose) :-
    somkb_now(T),
    object_pose_at_time(Obj, T, Pose).
