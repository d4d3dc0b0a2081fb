% SPDX-License-Identifier: BSD-3-Clause
%
% Semantic-map access with KnowRob's names and argument orders
% (knowrob_map_tools): root and child objects, dimensions, types, labels,
% articulation (hinged / prismatic joints) and opening trajectories.

%% map_root_objects(+Map, -Objects) is det.
%
% The objects describedInMap Map that are no other object's properPhysicalParts.
map_root_objects(Map, Objects) :-
    findall(O,
            ( rdf_has(O, 'http://knowrob.org/kb/knowrob.owl#describedInMap', Map),
              \+ rdf_has(_, 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', O)
            ),
            Os),
    sort(Os, Objects).

%% map_child_objects(+Obj, -Children) is det.
%
% The direct properPhysicalParts of Obj.
map_child_objects(Obj, Children) :-
    findall(C, rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', C), Cs),
    sort(Cs, Children).

%% map_child_object(?Obj, ?Child) is nondet.
map_child_object(Obj, Child) :-
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', Child).

%% map_object_dimensions(+Obj, -Width, -Depth, -Height) is semidet.
%
% In metres (unit-typed literals converted). Width is the y extent, depth x, height z.
map_object_dimensions(Obj, Width, Depth, Height) :-
    object_dimensions(Obj, Depth, Width, Height).

%% map_object_type(+Obj, -Class) is nondet.
%
% The most specific asserted classes of Obj (owl:NamedIndividual left out).
map_object_type(Obj, Class) :-
    rdf_has(Obj, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', Class),
    Class \== 'http://www.w3.org/2002/07/owl#NamedIndividual',
    \+ ( rdf_has(Obj, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', Other),
         Other \== Class,
         Other \== 'http://www.w3.org/2002/07/owl#NamedIndividual',
         rdfs_subclass_of(Other, Class)
       ).

%% map_object_label(+Obj, -Label) is semidet.
map_object_label(Obj, Label) :-
    rdf_has(Obj, 'http://www.w3.org/2000/01/rdf-schema#label', L),
    strip_literal_type(L, Label), !.

%% opening_trajectory(?Obj, -Points) is nondet.
%
% Obj's openingTrajectory as a list of [X, Y, Z] points (metres), in order.
opening_trajectory(Obj, Points) :-
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#openingTrajectory', Traj),
    findall(P, rdf_has(Traj, 'http://knowrob.org/kb/knowrob.owl#pointOnTrajectory', P), Ps),
    sort(Ps, Sorted),
    findall([X, Y, Z],
            ( member(P, Sorted),
              rdf_has_value(P, 'http://knowrob.org/kb/knowrob.owl#xCoord', X),
              rdf_has_value(P, 'http://knowrob.org/kb/knowrob.owl#yCoord', Y),
              rdf_has_value(P, 'http://knowrob.org/kb/knowrob.owl#zCoord', Z)
            ),
            Points).

%% object_joint(?Part, ?Joint, ?Type) is nondet.
%
% Joint is a HingedJoint or PrismaticJoint among Part's properPhysicalParts;
% Type is hinged or prismatic.
object_joint(Part, Joint, Type) :-
    rdf_has(Part, 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', Joint),
    (   rdfs_individual_of(Joint, 'http://knowrob.org/kb/knowrob.owl#HingedJoint')
    ->  Type = hinged
    ;   rdfs_individual_of(Joint, 'http://knowrob.org/kb/knowrob.owl#PrismaticJoint')
    ->  Type = prismatic
    ).

%% joint_limits(+Joint, -Min, -Max) is semidet.
%
% minJointValue / maxJointValue (radians for hinges, metres for prismatic joints).
joint_limits(Joint, Min, Max) :-
    rdf_has_value(Joint, 'http://knowrob.org/kb/knowrob.owl#minJointValue', Min),
    rdf_has_value(Joint, 'http://knowrob.org/kb/knowrob.owl#maxJointValue', Max), !.

%% opens_by_pulling(?Obj) is nondet.
%
% Obj is prismaticallyConnectedTo something (a drawer, a rack).
opens_by_pulling(Obj) :-
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#prismaticallyConnectedTo', _).
