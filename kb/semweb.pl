% SPDX-License-Identifier: BSD-3-Clause
%
% SWI-Prolog semweb predicates that KnowRob's code calls, with SWI's
% semantics, over somkb's store predicates (rdf/3, rdf_has/3,
% rdfs_subclass_of/2, rdfs_individual_of/2, rdf_global_id/2, rdf_load/2 in
% C++). Resources are full IRIs; rdf_meta expansion of prefix:local happens
% when SWI code is consulted (see the engine's library/modules.pl).

%% rdf_equal(?R1, ?R2): R1 and R2 are the same resource (prefix:local or IRI).
rdf_equal(X, Y) :- '$semweb_iri'(X, X1), '$semweb_iri'(Y, Y1), X1 = Y1.

'$semweb_iri'(X, X) :- var(X), !.
'$semweb_iri'(P:L, I) :- atom(P), atomic(L), !, rdf_global_id(P:L, I).
'$semweb_iri'(X, X).

%% rdf_split_url(?Prefix, ?Local, ?URL): URL is Prefix followed by Local,
%% Local the part after the last '#' or '/' (SWI's rdf_split_url/3).
rdf_split_url(Prefix, Local, URL) :-
    atom(URL), !,
    (   sub_atom(URL, B, 1, A, '#'), \+ ( sub_atom(URL, B2, 1, _, '#'), B2 > B )
    ->  B1 is B + 1, sub_atom(URL, 0, B1, _, Prefix), sub_atom(URL, _, A, 0, Local)
    ;   sub_atom(URL, B, 1, A, '/'), \+ ( sub_atom(URL, B2, 1, _, '/'), B2 > B )
    ->  B1 is B + 1, sub_atom(URL, 0, B1, _, Prefix), sub_atom(URL, _, A, 0, Local)
    ;   Prefix = '', Local = URL
    ).
rdf_split_url(Prefix, Local, URL) :- atom_concat(Prefix, Local, URL).

%% rdfs_subproperty_of(?Sub, ?Super): reflexive-transitive rdfs:subPropertyOf.
rdfs_subproperty_of(Sub, Super) :-
    nonvar(Sub), !,
    '$semweb_iri'(Super, Super1),
    '$semweb_closure'(Sub, 'http://www.w3.org/2000/01/rdf-schema#subPropertyOf', up, Super1).
rdfs_subproperty_of(Sub, Super) :-
    nonvar(Super), !,
    '$semweb_iri'(Sub, Sub1),
    '$semweb_closure'(Super, 'http://www.w3.org/2000/01/rdf-schema#subPropertyOf', down, Sub1).
rdfs_subproperty_of(Sub, Super) :-
    rdf_current_predicate(Sub),
    rdfs_subproperty_of(Sub, Super).

% The nodes reachable from R over P (R first), each once.
'$semweb_closure'(R0, P, Dir, R) :-
    '$semweb_iri'(R0, R1),
    '$semweb_reach'([R1], P, Dir, [R1], All),
    member(R, All).
'$semweb_reach'([], _, _, Seen, All) :- reverse(Seen, All).
'$semweb_reach'([X|Xs], P, Dir, Seen, All) :-
    (   Dir == up -> findall(Y, rdf(X, P, Y), Ys) ; findall(Y, rdf(Y, P, X), Ys) ),
    '$semweb_new'(Ys, Seen, New, Seen1),
    append(Xs, New, Frontier),
    '$semweb_reach'(Frontier, P, Dir, Seen1, All).
'$semweb_new'([], S, [], S).
'$semweb_new'([Y|Ys], S, New, S1) :-
    (   memberchk(Y, S) -> '$semweb_new'(Ys, S, New, S1)
    ;   New = [Y|New1], '$semweb_new'(Ys, [Y|S], New1, S1)
    ).

%% rdf_reachable(?S, +P, ?O): O is reachable from S over P and its
%% sub-properties (reflexive, transitive).
rdf_reachable(S, P, O) :-
    nonvar(S), !,
    '$semweb_iri'(S, S1), '$semweb_iri'(P, P1),
    '$semweb_reach_has'([S1], P1, up, [S1], All),
    '$semweb_iri'(O, O1),
    member(O1, All).
rdf_reachable(S, P, O) :-
    nonvar(O), !,
    '$semweb_iri'(O, O1), '$semweb_iri'(P, P1),
    '$semweb_reach_has'([O1], P1, down, [O1], All),
    '$semweb_iri'(S, S1),
    member(S1, All).
rdf_reachable(S, P, O) :-
    rdf_has(S, P, _), rdf_reachable(S, P, O).
'$semweb_reach_has'([], _, _, Seen, All) :- reverse(Seen, All).
'$semweb_reach_has'([X|Xs], P, Dir, Seen, All) :-
    (   Dir == up -> findall(Y, rdf_has(X, P, Y), Ys) ; findall(Y, rdf_has(Y, P, X), Ys) ),
    '$semweb_new'(Ys, Seen, New, Seen1),
    append(Xs, New, Frontier),
    '$semweb_reach_has'(Frontier, P, Dir, Seen1, All).

%% rdf_has(?S, ?P, ?O, -RealP): as rdf_has/3; RealP the property of the triple.
rdf_has(S, P, O, RealP) :-
    (   nonvar(P) -> rdfs_subproperty_of(RealP, P) ; true ),
    rdf(S, RealP, O),
    (   var(P) -> P = RealP ; true ).

%% rdf_subject(?S): S is the subject of a triple (each once).
rdf_subject(S) :-
    nonvar(S), !, '$semweb_iri'(S, S1), once(rdf(S1, _, _)).
rdf_subject(S) :-
    findall(X, rdf(X, _, _), Xs), sort(Xs, Ss), member(S, Ss).

%% rdf_current_predicate(?P): P is the predicate of a triple (each once).
rdf_current_predicate(P) :-
    nonvar(P), !, '$semweb_iri'(P, P1), once(rdf(_, P1, _)).
rdf_current_predicate(P) :-
    findall(X, rdf(_, X, _), Xs), sort(Xs, Ps), member(P, Ps).

%% rdfs_instance_of(?I, ?C): SWI's older name of rdfs_individual_of/2.
rdfs_instance_of(I, C) :- rdfs_individual_of(I, C).

%% owl_direct_subclass_of(?Sub, ?Super): an asserted rdfs:subClassOf, or Sub itself.
owl_direct_subclass_of(Sub, Super) :-
    rdf(Sub, 'http://www.w3.org/2000/01/rdf-schema#subClassOf', Super).

%% rdfs_label(?R, -Label), rdfs_label(?R, ?Lang, -Label): rdfs:label (or a
%% sub-property) as text; R's local name when it has no label.
rdfs_label(R, Label) :- rdfs_label(R, _, Label).
rdfs_label(R, Lang, Label) :-
    (   rdf_has(R, 'http://www.w3.org/2000/01/rdf-schema#label', L)
    *-> '$semweb_text'(L, Lang, Label)
    ;   nonvar(R), atom(R), rdf_split_url(_, Label, R), Label \== ''
    ).
'$semweb_text'(literal(lang(Lang, V)), Lang, V) :- !.
'$semweb_text'(literal(type(_, V)), _, V) :- !.
'$semweb_text'(literal(V), _, V).

%% rdfs_member(?Elem, +Set): Elem is a member of the RDF collection or container Set.
rdfs_member(E, Set) :-
    '$semweb_iri'(Set, S),
    (   rdf(S, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#first', _)
    ->  '$semweb_list_member'(S, E)
    ;   rdf(S, P, E), atom(P),
        atom_concat('http://www.w3.org/1999/02/22-rdf-syntax-ns#_', N, P), atom_number(N, _)
    ).
'$semweb_list_member'(L, E) :-
    rdf(L, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#first', E).
'$semweb_list_member'(L, E) :-
    rdf(L, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#rest', R),
    R \== 'http://www.w3.org/1999/02/22-rdf-syntax-ns#nil',
    '$semweb_list_member'(R, E).

%% rdf_graph(?G): G names a graph that holds triples.
rdf_graph(G) :- '$somkb_rdf_graphs'(Gs), member(G, Gs).

%% rdf_statistics(?Key): triples(N), graphs(N).
rdf_statistics(triples(N)) :- '$somkb_rdf_triples'(N).
rdf_statistics(graphs(N)) :- '$somkb_rdf_graphs'(Gs), length(Gs, N).

%% concat_atom(+List, -Atom), concat_atom(+List, +Sep, -Atom): the old names
%% of atomic_list_concat/2,3.
concat_atom(L, A) :- atomic_list_concat(L, A).
concat_atom(L, Sep, A) :- atomic_list_concat(L, Sep, A).

%% print_message(+Kind, +Term): informational kinds are silent (as with -q);
%% errors and warnings go to user_error.
print_message(Kind, _) :- memberchk(Kind, [silent, informational, banner, help]), !.
print_message(Kind, Term) :- format(user_error, "~w: ~q~n", [Kind, Term]).

%% rdfs_list_to_prolog_list(+RDFList, -List): the members of an RDF
%% collection, in order (rdf:first / rdf:rest down to rdf:nil).
rdfs_list_to_prolog_list(L0, List) :-
    '$semweb_iri'(L0, L),
    '$semweb_rdf_list'(L, List).
'$semweb_rdf_list'('http://www.w3.org/1999/02/22-rdf-syntax-ns#nil', []) :- !.
'$semweb_rdf_list'(L, [H|T]) :-
    rdf(L, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#first', H), !,
    rdf(L, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#rest', R),
    '$semweb_rdf_list'(R, T).

%% rdf_bnode(-Id), rdf_node(-Id): a new blank-node identifier ('_:...'),
%% unique across asks (time-stamped).
rdf_bnode(Id) :-
    get_time(T), S is round(T * 1000000), R is random(1000000000),
    atomic_list_concat(['_:somkb_bnode', S, '_', R], Id).
rdf_node(Id) :- rdf_bnode(Id).

%% rdf_match_label(+How, +Search, +Label): SWI's text match, case-insensitive;
%% How is exact, icase, prefix, substring or word.
rdf_match_label(How, Search, Label) :-
    downcase_atom(Search, S), downcase_atom(Label, L),
    (   ( How == exact ; How == icase ) -> S == L
    ;   How == prefix -> sub_atom(L, 0, _, _, S)
    ;   How == substring -> sub_atom(L, _, _, _, S)
    ;   How == word -> atomic_list_concat(Words, ' ', L), memberchk(S, Words)
    ;   throw(error(domain_error(match_type, How), rdf_match_label/3))
    ).

%% string_to_list(?String, ?Codes): the old name of string_codes/2.
string_to_list(S, L) :- string_codes(S, L).

%% ugraphs (V-Neighbours pairs, sorted): vertices/2, neighbors/3,
%% neighbours/3, del_vertices/3, transitive_closure/2.
vertices(Graph, Vertices) :- findall(V, member(V-_, Graph), Vertices).
neighbors(V, Graph, Neighbors) :- member(V0-Neighbors, Graph), V0 == V, !.
neighbours(V, Graph, Neighbors) :- neighbors(V, Graph, Neighbors).
del_vertices(Graph, Vertices, NewGraph) :-
    sort(Vertices, Del),
    findall(V-Ns, ( member(V-Ns0, Graph), \+ memberchk(V, Del),
                    '$ug_without'(Ns0, Del, Ns) ), NewGraph).
'$ug_without'([], _, []).
'$ug_without'([X|Xs], Del, Ys) :-
    (   memberchk(X, Del) -> Ys = Ys1 ; Ys = [X|Ys1] ),
    '$ug_without'(Xs, Del, Ys1).
% Warshall: for each vertex V, every vertex that reaches V also reaches V's neighbours.
transitive_closure(Graph, Closure) :- '$ug_warshall'(Graph, Graph, Closure).
'$ug_warshall'([], Closure, Closure).
'$ug_warshall'([V-_|Vs], Graph0, Closure) :-
    memberchk(V-Y, Graph0),
    '$ug_warshall_step'(Graph0, V, Y, Graph1),
    '$ug_warshall'(Vs, Graph1, Closure).
'$ug_warshall_step'([], _, _, []).
'$ug_warshall_step'([X-N|G], V, Y, [X-N1|G1]) :-
    (   memberchk(V, N) -> append(N, Y, N2), sort(N2, N1) ; N1 = N ),
    '$ug_warshall_step'(G, V, Y, G1).

%% rdf_save_header(+Out, +Options), rdf_save_subject(+Out, +Subject, +Options),
%% rdf_save_footer(+Out): an RDF/XML document written in pieces on an open
%% stream (SWI's rdf_db). The header declares the known prefixes (and
%% xml:base from base_uri(B) unless write_xml_base(false)); Options of
%% rdf_save_subject/3 is graph(G) in a list, a graph name, or unbound (all).
rdf_save_header(Out, Options) :-
    must_be(list, Options),
    (   memberchk(write_xml_base(false), Options) -> Base = ''
    ;   memberchk(base_uri(B), Options), atom(B) -> Base = B
    ;   Base = ''
    ),
    '$somkb_rdf_xml_header'(Base, Text),
    write(Out, Text).

rdf_save_subject(Out, Subject, Options) :-
    (   var(Options) -> true
    ;   is_list(Options) -> ( memberchk(graph(G0), Options) -> G = G0 ; true )
    ;   G = Options
    ),
    '$somkb_rdf_xml_subject'(Subject, G, Text),
    write(Out, Text).

rdf_save_footer(Out) :-
    write(Out, '</rdf:RDF>\n').
