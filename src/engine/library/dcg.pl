% SPDX-License-Identifier: BSD-3-Clause
%
% DCG rules (Head --> Body): consult translates each with
% dcg_translate_rule/2, and phrase/2,3 call the translated nonterminals.
% The translation is the usual one: S0/S threaded through the body, lists
% and strings as terminals, {}/1 as plain goals, !, \+, call//N, and
% pushback (Head, PB --> Body). A module qualifier is dropped (one module).

dcg_translate_rule((LP --> RB), Clause) :-
    (   nonvar(LP), LP = (H, PB)
    ->  '$dcg_nonterminal'(H, S0, S, H1),
        '$dcg_body'(RB, S0, S1, B1),
        '$dcg_terminals'(PB, S, S1, B2),
        Clause = (H1 :- B1, B2)
    ;   '$dcg_nonterminal'(LP, S0, S, H1),
        '$dcg_body'(RB, S0, S, B1),
        Clause = (H1 :- B1)
    ).

'$dcg_nonterminal'(H, _, _, _) :-
    var(H), !,
    throw(error(instantiation_error, context(dcg_translate_rule/2, _))).
'$dcg_nonterminal'(H, S0, S, H1) :-
    callable(H), !,
    H =.. L0,
    append(L0, [S0, S], L1),
    H1 =.. L1.
'$dcg_nonterminal'(H, _, _, _) :-
    throw(error(type_error(callable, H), context(dcg_translate_rule/2, _))).

'$dcg_body'(V, S0, S, phrase(V, S0, S)) :- var(V), !.
'$dcg_body'((A, B), S0, S, (GA, GB)) :- !,
    '$dcg_body'(A, S0, S1, GA),
    '$dcg_body'(B, S1, S, GB).
'$dcg_body'((A ; B), S0, S, (GA ; GB)) :- !,
    '$dcg_body'(A, S0, S, GA),
    '$dcg_body'(B, S0, S, GB).
'$dcg_body'((C -> T), S0, S, (GC -> GT)) :- !,
    '$dcg_body'(C, S0, S1, GC),
    '$dcg_body'(T, S1, S, GT).
'$dcg_body'(\+ A, S0, S, (\+ GA, S0 = S)) :- !,
    '$dcg_body'(A, S0, _, GA).
'$dcg_body'({G}, S0, S, (G, S0 = S)) :- !.
'$dcg_body'(_:B, S0, S, G) :- !, '$dcg_body'(B, S0, S, G).
'$dcg_body'(!, S0, S, (!, S0 = S)) :- !.
'$dcg_body'([], S0, S, S0 = S) :- !.
'$dcg_body'(L, S0, S, G) :- is_list(L), !, '$dcg_terminals'(L, S0, S, G).
'$dcg_body'(L, S0, S, G) :- string(L), !,
    string_codes(L, Cs),
    '$dcg_terminals'(Cs, S0, S, G).
'$dcg_body'(call(G0), S0, S, call(G0, S0, S)) :- !.
'$dcg_body'(G0, S0, S, G) :-
    compound(G0), G0 =.. [call, F|As], !,
    append(As, [S0, S], As1),
    G =.. [call, F|As1].
'$dcg_body'(NT, S0, S, G) :- '$dcg_nonterminal'(NT, S0, S, G).

'$dcg_terminals'(L, S0, S, S0 = L1) :- is_list(L), !, append(L, S, L1).
'$dcg_terminals'(L, S0, S, G) :- string(L), !,
    string_codes(L, Cs),
    '$dcg_terminals'(Cs, S0, S, G).
'$dcg_terminals'(L, _, _, _) :-
    throw(error(type_error(list, L), context(dcg_translate_rule/2, _))).

% phrase(:Body, ?List[, ?Rest]): List (less Rest) is parsed by Body.
phrase(Body, List) :-
    phrase(Body, List, []).
phrase(Body, List, Rest) :-
    (   var(Body) -> throw(error(instantiation_error, context(phrase/3, _))) ; true ),
    (   callable(Body) -> true ; throw(error(type_error(callable, Body), context(phrase/3, _))) ),
    '$dcg_body'(Body, S0, S, Goal),
    S0 = List, S = Rest,
    call(Goal).
