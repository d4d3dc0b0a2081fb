% SPDX-License-Identifier: BSD-3-Clause
%
% RDF helpers over the store predicates that somkb registers in C++
% (rdf/3,4, rdf_has/3, owl_has/3, rdfs_subclass_of/2, rdfs_individual_of/2,
% rdf_assert/3,4, rdf_retractall/3,4, rdf_register_prefix/2, rdf_global_id/2).

%% rdf_triple(?Property, ?Subject, ?Object) is nondet.
%
% KnowRob's rdfs_computable triple: the asserted triples (with
% sub-properties and inverses) and, for a property declared computable
% (computable:target / computable:command, as comp_spatial.owl declares
% them; built-in defaults for the spatial relations), the computed ones.
rdf_triple(P, S, O) :-
    rdf_has(S, P, O).
rdf_triple(P, S, O) :-
    nonvar(P),
    somkb_computable_commands(P, Commands),
    member(Command, Commands),
    call(Command, S, O).

somkb_computable_commands(P, Commands) :-
    somkb_computables(P, Commands), !.
somkb_computable_commands(P, Commands) :-
    rdf_global_id(P, Iri),
    findall(C, somkb_default_computable(Iri, C), Commands),
    Commands \== [].

%% strip_literal_type(+Literal, -Value) is det.
%
% The lexical value of literal(type(T, V)), literal(lang(L, V)) or
% literal(V); anything else is returned unchanged (as KnowRob's).
strip_literal_type(literal(type(_, V)), V) :- !.
strip_literal_type(literal(lang(_, V)), V) :- !.
strip_literal_type(literal(V), V) :- !.
strip_literal_type(V, V).

%% rdf_has_value(?S, +P, -Number) is nondet.
%
% The numeric value of a literal property, in SI units (unit-typed
% literals are converted; plain numbers are taken as SI).
rdf_has_value(S, P, Number) :-
    rdf_has(S, P, Literal),
    somkb_si_value(Literal, Number).
