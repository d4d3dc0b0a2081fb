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

%% map_child_objects(+Obj, -Children) is semidet.
%
% KnowRob's definition: the sorted properPhysicalParts of Obj, parts of parts
% included (the property is transitive), joints (Connection-Physical) left
% out; fails when there are none. map_direct_parts/2 is somkb's own reading.
map_child_objects(Obj, Children) :-
    setof(C, map_child_object(Obj, C), Children).

%% map_child_object(?Obj, ?Child) is nondet.
map_child_object(Obj, Child) :-
    owl_has(Obj, 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', Child),
    \+ rdfs_individual_of(Child, 'http://knowrob.org/kb/knowrob.owl#Connection-Physical').

%% map_direct_parts(+Obj, -Parts) is det.
%
% The direct properPhysicalParts of Obj, joints included, sorted; [] when
% none (what the map page and the mapping checks read as an object's parts).
map_direct_parts(Obj, Parts) :-
    findall(C, rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', C), Cs),
    sort(Cs, Parts).

%% object_dimensions(?Obj, ?Depth, ?Width, ?Height) is nondet.
%
% KnowRob's definition: the lexical forms (atoms, as written, no unit
% conversion) of depthOfObject, widthOfObject and heightOfObject, or of
% srdl2comp:box_size ("D W H"). object_extents/4 gives numbers in metres.
object_dimensions(Obj, Depth, Width, Height) :-
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#depthOfObject', literal(type(_, Depth))),
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#widthOfObject', literal(type(_, Width))),
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#heightOfObject', literal(type(_, Height))).
object_dimensions(Obj, Depth, Width, Height) :-
    rdf_has(Obj, 'http://knowrob.org/kb/srdl2-comp.owl#box_size', literal(type(_, Vector))),
    split_string(Vector, " ", " ", Parts),
    exclude(==(""), Parts, [D, W, H]),
    number_string(Depth, D), number_string(Width, W), number_string(Height, H).

%% map_object_dimensions(+Obj, -Width, -Depth, -Height) is semidet.
%
% In metres (unit-typed literals converted). Width is the y extent, depth x, height z.
map_object_dimensions(Obj, Width, Depth, Height) :-
    object_extents(Obj, Depth, Width, Height).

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

% KnowRob's knowrob_objects and semantic_map_utils predicates, with their
% names and answers.

%% map_instance(?Map): Map is a SemanticEnvironmentMap.
map_instance(Map) :-
    rdf_has(Map, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type',
            'http://knowrob.org/kb/knowrob.owl#SemanticEnvironmentMap').

%% map_root_object(?Map, ?Obj): Obj is describedInMap Map and is a storage
%% construct, a wall, a piece of furniture or a counter top.
map_root_object(Map, Obj) :-
    owl_has(Obj, 'http://knowrob.org/kb/knowrob.owl#describedInMap', Map),
    once(( member(C, ['StorageConstruct', 'WallOfAConstruction', 'FurniturePiece', 'CounterTop']),
           atom_concat('http://knowrob.org/kb/knowrob.owl#', C, Class),
           owl_individual_of(Obj, Class) )).

%% map_object_info(?Info): [Obj, Class, Pose, [Depth, Width, Height]] of each
%% root object of each map (Pose: 16 numbers, row-major).
map_object_info([Obj, Class, Pose, [D, W, H]]) :-
    map_instance(Map),
    map_root_object(Map, Obj),
    map_object_type(Obj, Class),
    current_object_pose(Obj, Pose),
    map_object_dimensions(Obj, W, D, H).

%% storagePlaceFor(?Place, ?ObjOrClass): Place is a StorageConstruct whose
%% class has typePrimaryFunction-StoragePlaceFor some C, and ObjOrClass is an
%% individual of C or a subclass of it.
storagePlaceFor(Place, ObjOrClass) :-
    storagePlaceForBecause(Place, ObjOrClass, _).

%% storagePlaceForBecause(?Place, ?ObjOrClass, ?Because): as storagePlaceFor/2,
%% Because the class C of the restriction.
storagePlaceForBecause(Place, Obj, Because) :-
    '$somkb_storage_for'(PlaceClass, Because),
    owl_individual_of(Obj, Because),
    owl_individual_of(Place, PlaceClass).
storagePlaceForBecause(Place, Class, Because) :-
    '$somkb_storage_for'(PlaceClass, Because),
    owl_individual_of(Place, PlaceClass),
    atom(Class), \+ sub_atom(Class, 0, _, _, '_:'),
    owl_subclass_of(Class, Because).
'$somkb_storage_for'(PlaceClass, Because) :-
    rdf(R, 'http://www.w3.org/2002/07/owl#onProperty',
        'http://knowrob.org/kb/knowrob.owl#typePrimaryFunction-StoragePlaceFor'),
    rdf(R, 'http://www.w3.org/2002/07/owl#someValuesFrom', Because),
    rdf(Restricted, 'http://www.w3.org/2000/01/rdf-schema#subClassOf', R),
    rdfs_subclass_of(PlaceClass, Restricted),
    rdfs_subclass_of(PlaceClass, 'http://knowrob.org/kb/knowrob.owl#StorageConstruct').

%% rotmat_to_list(+Matrix, -Pose): the 16 entries m00 ... m33 of a
%% RotationMatrix3D (asserted or computed), as numbers, row-major.
rotmat_to_list(Matrix, Pose) :-
    findall(I-J, (between(0, 3, I), between(0, 3, J)), Cells),
    '$somkb_matrix_cells'(Cells, Matrix, Pose).
'$somkb_matrix_cells'([], _, []).
'$somkb_matrix_cells'([I-J|Cells], Matrix, [X|Xs]) :-
    atomic_list_concat(['http://knowrob.org/kb/knowrob.owl#m', I, J], P),
    rdf_triple(P, Matrix, Literal), !,
    strip_literal_type(Literal, Text),
    (   number(Text) -> X = Text ; atom_number(Text, X) ),
    '$somkb_matrix_cells'(Cells, Matrix, Xs).

%% object_color(?Obj, ?Color): mainColorOfObject as written ('R G B A').
object_color(Obj, Color) :-
    rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#mainColorOfObject', literal(type(_, Color))).

%% object_assert_color(+Obj, +Color): Color an atom 'R G B A', or [R,G,B] or
%% [R,G,B,A]; asserted as an xsd:string mainColorOfObject.
object_assert_color(Obj, [R, G, B]) :- !, object_assert_color(Obj, [R, G, B, 1.0]).
object_assert_color(Obj, [R, G, B, A]) :- !,
    atomic_list_concat([R, G, B, A], ' ', Color),
    object_assert_color(Obj, Color).
object_assert_color(Obj, Color) :-
    atom(Color),
    rdf_assert(Obj, 'http://knowrob.org/kb/knowrob.owl#mainColorOfObject',
               literal(type('http://www.w3.org/2001/XMLSchema#string', Color))).

%% object_assert_dimensions(+Obj, +Height, +Width, +Depth): asserted as
%% xsd:float literals, in KnowRob's argument order.
object_assert_dimensions(Obj, Height, Width, Depth) :-
    Float = 'http://www.w3.org/2001/XMLSchema#float',
    rdf_assert(Obj, 'http://knowrob.org/kb/knowrob.owl#depthOfObject', literal(type(Float, Depth))),
    rdf_assert(Obj, 'http://knowrob.org/kb/knowrob.owl#widthOfObject', literal(type(Float, Width))),
    rdf_assert(Obj, 'http://knowrob.org/kb/knowrob.owl#heightOfObject', literal(type(Float, Height))).

%% delete_object_information(+Obj): retracts Obj's perceptions and every
%% triple with Obj as subject or object.
delete_object_information(Obj) :-
    forall(rdf_has(P, 'http://knowrob.org/kb/knowrob.owl#objectActedOn', Obj),
           rdf_retractall(P, _, _)),
    rdf_retractall(Obj, _, _),
    rdf_retractall(_, _, Obj).

%% delete_object_information_recursive(+Obj): the same, with the poses
%% (eventOccursAt) of its perceptions, then for its parts and the objects
%% describedInMap Obj.
delete_object_information_recursive(Obj) :-
    findall(P-M, ( rdf_has(P, 'http://knowrob.org/kb/knowrob.owl#objectActedOn', Obj),
                   rdf_has(P, 'http://knowrob.org/kb/knowrob.owl#eventOccursAt', M) ), PMs),
    forall(member(P-M, PMs), ( rdf_retractall(P, _, _), rdf_retractall(M, _, _) )),
    findall(C, ( rdf_has(Obj, 'http://knowrob.org/kb/knowrob.owl#parts', C)
               ; rdf_has(C, 'http://knowrob.org/kb/knowrob.owl#describedInMap', Obj) ), Children),
    rdf_retractall(Obj, _, _),
    rdf_retractall(_, _, Obj),
    forall(member(C, Children), delete_object_information_recursive(C)).
