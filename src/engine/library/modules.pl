% SPDX-License-Identifier: BSD-3-Clause
%
% SWI-Prolog's module and semweb declarations, for code written for
% SWI-Prolog (KnowRob's modules). somkb has one predicate space: Module:Goal
% calls Goal, module/2 and the module qualifiers of clauses and declarations
% are accepted and dropped (the consult loop handles module/2, use_module and
% conditional compilation; see src/engine/engine.cc).

:- op(1150, fx, rdf_meta).
:- op(1150, fx, thread_local).
:- op(1150, fx, volatile).
:- op(1150, fx, public).

:- dynamic(library_directory/1).
:- dynamic(file_search_path/2).
:- dynamic('$rdf_meta'/3).

':'(_, Goal) :- call(Goal).
':'(_, G, A) :- call(G, A).
':'(_, G, A, B) :- call(G, A, B).
':'(_, G, A, B, C) :- call(G, A, B, C).
':'(_, G, A, B, C, D) :- call(G, A, B, C, D).
':'(_, G, A, B, C, D, E) :- call(G, A, B, C, D, E).
':'(_, G, A, B, C, D, E, F) :- call(G, A, B, C, D, E, F).

meta_predicate(_).
module_transparent(_).
public(_).
volatile(_).

% Declarations whose predicate indicators may be module-qualified.
thread_local(Spec) :- '$declare'(dynamic, Spec).
'$declare'(Kind, Spec) :-
    '$strip_pis'(Spec, PIs),
    forall(member(PI, PIs), ( '$unforeign'(PI), Decl =.. [Kind, PI], call(Decl) )).
'$strip_pis'(V, _) :- var(V), !, throw(error(instantiation_error, _)).
'$strip_pis'(_:S, PIs) :- !, '$strip_pis'(S, PIs).
'$strip_pis'((A, B), PIs) :- !, '$strip_pis'(A, P1), '$strip_pis'(B, P2), append(P1, P2, PIs).
'$strip_pis'([], []) :- !.
'$strip_pis'([A|B], PIs) :- !, '$strip_pis'(A, P1), '$strip_pis'(B, P2), append(P1, P2, PIs).
'$strip_pis'(PI, [PI]).

% rdf_meta(+Heads): arguments declared r (resource), o (object) or t (term)
% of later clauses and goals written prefix:local are expanded to full IRIs
% when the clause is consulted, as SWI-Prolog's rdf_meta does.
rdf_meta(Spec) :-
    '$strip_pis'(Spec, Heads),
    forall(member(H, Heads),
           ( functor(H, N, A),
             retractall('$rdf_meta'(N, A, _)),
             assertz('$rdf_meta'(N, A, H)) )).

% SWI-Prolog's own declarations for the semweb predicates.
:- rdf_meta
    rdf(r, r, o), rdf(r, r, o, ?), rdf_has(r, r, o), rdf_has(r, r, o, -),
    rdf_reachable(r, r, o), rdf_reachable(r, r, o, +, ?),
    rdf_assert(r, r, o), rdf_assert(r, r, o, +),
    rdf_retractall(r, r, o), rdf_retractall(r, r, o, ?),
    rdf_update(r, r, o, t), rdf_equal(o, o), rdf_subject(r), rdf_resource(r),
    rdf_current_predicate(r), rdf_global_object(o, o), rdf_global_term(t, t),
    rdfs_subclass_of(r, r), rdfs_subproperty_of(r, r), rdfs_individual_of(r, r),
    rdfs_instance_of(r, r), rdfs_label(r, -), rdfs_label(r, ?, -), rdfs_member(r, r),
    rdfs_list_to_prolog_list(r, -), rdfs_class_property(r, r), rdfs_domain(r, r),
    rdfs_range(r, r),
    owl_has(r, r, o), owl_has_direct(r, r, o), owl_individual_of(r, r),
    owl_subclass_of(r, r), owl_direct_subclass_of(r, r), owl_same_as(r, r),
    owl_restriction_on(r, t), owl_property_range_on_class(r, r, r),
    owl_cardinality_on_class(r, r, -), owl_cardinality_on_subject(r, r, -),
    owl_satisfies(r, t), owl_has_value(r, r, o), owl_inverse_property(r, r),
    rdf_triple(r, r, o).

% '$rdf_meta_expand'(+Clause, -Expanded): the clause with the declared
% arguments of its head and body goals expanded.
'$rdf_meta_expand'((H :- B), (H1 :- B1)) :- !,
    '$rdfm_goal'(H, H1),
    '$rdfm_body'(B, B1).
'$rdf_meta_expand'(H, H1) :- '$rdfm_goal'(H, H1).

'$rdfm_body'(V, V) :- var(V), !.
'$rdfm_body'(M:G, M:G1) :- !, '$rdfm_body'(G, G1).
'$rdfm_body'((A, B), (A1, B1)) :- !, '$rdfm_body'(A, A1), '$rdfm_body'(B, B1).
'$rdfm_body'((A ; B), (A1 ; B1)) :- !, '$rdfm_body'(A, A1), '$rdfm_body'(B, B1).
'$rdfm_body'((A -> B), (A1 -> B1)) :- !, '$rdfm_body'(A, A1), '$rdfm_body'(B, B1).
'$rdfm_body'((A *-> B), (A1 *-> B1)) :- !, '$rdfm_body'(A, A1), '$rdfm_body'(B, B1).
'$rdfm_body'(\+ A, \+ A1) :- !, '$rdfm_body'(A, A1).
'$rdfm_body'(V^A, V^A1) :- !, '$rdfm_body'(A, A1).
'$rdfm_body'(G, G1) :-
    '$rdfm_meta_args'(G, Ms), !,
    G =.. [N|As],
    '$rdfm_meta_list'(Ms, As, As1),
    G1 =.. [N|As1].
'$rdfm_body'(G, G1) :- '$rdfm_goal'(G, G1).

% Control predicates whose arguments are goals (0) or kept (-).
'$rdfm_meta_args'(findall(_, _, _), [-, 0, -]).
'$rdfm_meta_args'(findall(_, _, _, _), [-, 0, -, -]).
'$rdfm_meta_args'(forall(_, _), [0, 0]).
'$rdfm_meta_args'(aggregate_all(_, _, _), [-, 0, -]).
'$rdfm_meta_args'(setof(_, _, _), [-, 0, -]).
'$rdfm_meta_args'(bagof(_, _, _), [-, 0, -]).
'$rdfm_meta_args'(once(_), [0]).
'$rdfm_meta_args'(ignore(_), [0]).
'$rdfm_meta_args'(call(_), [0]).
'$rdfm_meta_args'(catch(_, _, _), [0, -, 0]).
'$rdfm_meta_args'(with_output_to(_, _), [-, 0]).

'$rdfm_meta_list'([], [], []).
'$rdfm_meta_list'([M|Ms], [A|As], [B|Bs]) :-
    ( M == 0 -> '$rdfm_body'(A, B) ; B = A ),
    '$rdfm_meta_list'(Ms, As, Bs).

'$rdfm_goal'(G, G1) :-
    callable(G), functor(G, N, Ar), '$rdf_meta'(N, Ar, Spec), !,
    G =.. [N|As], Spec =.. [_|Ss],
    '$rdfm_args'(Ss, As, As1),
    G1 =.. [N|As1].
'$rdfm_goal'(G, G).

'$rdfm_args'([], [], []).
'$rdfm_args'([S|Ss], [A|As], [B|Bs]) :- '$rdfm_arg'(S, A, B), '$rdfm_args'(Ss, As, Bs).

'$rdfm_arg'(r, A, B) :- !, '$rdfm_resource'(A, B).
'$rdfm_arg'(o, A, B) :- !, '$rdfm_object'(A, B).
'$rdfm_arg'(t, A, B) :- !, '$rdfm_term'(A, B).
'$rdfm_arg'(_, A, A).

'$rdfm_resource'(A, B) :-
    nonvar(A), A = P:L, atom(P), atomic(L),
    catch(rdf_global_id(P:L, B0), _, fail), !,
    B = B0.
'$rdfm_resource'(A, A).

'$rdfm_object'(A, A) :- var(A), !.
'$rdfm_object'(literal(type(T, V)), literal(type(T1, V))) :- !, '$rdfm_resource'(T, T1).
'$rdfm_object'(A, B) :- '$rdfm_resource'(A, B).

'$rdfm_term'(A, A) :- \+ compound(A), !.
'$rdfm_term'(P:L, B) :- atom(P), atomic(L), '$rdfm_resource'(P:L, B), B \== P:L, !.
'$rdfm_term'(A, B) :- A =.. [F|As], '$rdfm_terms'(As, Bs), B =.. [F|Bs].
'$rdfm_terms'([], []).
'$rdfm_terms'([A|As], [B|Bs]) :- '$rdfm_term'(A, B), '$rdfm_terms'(As, Bs).

% expand_term(+Term, -Expanded): no term_expansion hooks here; a DCG rule is
% translated as consult translates it.
expand_term(T, X) :- var(T), !, X = T.
expand_term((H --> B), X) :- catch(dcg_translate_rule((H --> B), X0), _, fail), !, X = X0.
expand_term(T, T).

% current_predicate(?Name, ?Head): Head is a defined predicate's most
% general goal (SWI-Prolog's current_predicate/2; a module qualifier is dropped).
current_predicate(Name, _:Head) :- !, current_predicate(Name, Head).
current_predicate(Name, Head) :-
    nonvar(Head), !,
    functor(Head, Name, Arity),
    current_predicate(Name/Arity).
current_predicate(Name, Head) :-
    current_predicate(Name/Arity),
    functor(Head, Name, Arity).

% SWI-Prolog flags that KnowRob sets; accepted and kept (they change nothing here).
:- create_prolog_flag(float_format, '', []).
:- create_prolog_flag(toplevel_print_anon, true, []).
:- create_prolog_flag(toplevel_print_options, [], []).
