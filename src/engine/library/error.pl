% SPDX-License-Identifier: MIT
% Argument checks that raise ISO error terms (SWI-Prolog's library(error)).

% must_be(+Type, @Term): succeeds if Term is of Type, else throws
% instantiation_error, type_error(Type, Term) or domain_error(Type, Term).
must_be(Type, X) :-
    '$must_be'(Type, X).

'$must_be'(Type, X) :-
    (   '$has_type'(Type, X)
    ->  true
    ;   '$not_type'(Type, X)
    ).

'$not_type'(list, X) :-
    !,
    '$must_be_list'(X).
'$not_type'(Type, X) :-
    var(X),
    Type \== var,
    !,
    throw(error(instantiation_error, _)).
'$not_type'(positive_integer, X) :-
    integer(X),
    !,
    throw(error(type_error(positive_integer, X), _)).
'$not_type'(nonneg, X) :-
    integer(X),
    !,
    throw(error(type_error(nonneg, X), _)).
'$not_type'(oneof(L), X) :-
    !,
    throw(error(domain_error(oneof(L), X), _)).
'$not_type'(between(L, H), X) :-
    number(X),
    !,
    throw(error(domain_error(between(L, H), X), _)).
'$not_type'(between(L, _), X) :-
    integer(L),
    !,
    throw(error(type_error(integer, X), _)).
'$not_type'(between(_, _), X) :-
    !,
    throw(error(type_error(number, X), _)).
'$not_type'(var, X) :-
    !,
    throw(error(uninstantiation_error(X), _)).
'$not_type'(Type, X) :-
    '$known_type'(Type),
    !,
    throw(error(type_error(Type, X), _)).
'$not_type'(Type, _) :-
    throw(error(existence_error(type, Type), _)).

'$known_type'(T) :-
    memberchk(T, [atom, atomic, callable, var, nonvar, integer, float, number,
                  compound, boolean, list, proper_list, list_or_partial_list,
                  string, text, chars, codes, positive_integer, nonneg,
                  acyclic, ground, any]).

'$has_type'(any, _).
'$has_type'(atom, X) :- atom(X).
'$has_type'(atomic, X) :- atomic(X).
'$has_type'(callable, X) :- callable(X).
'$has_type'(var, X) :- var(X).
'$has_type'(nonvar, X) :- nonvar(X).
'$has_type'(integer, X) :- integer(X).
'$has_type'(float, X) :- float(X).
'$has_type'(number, X) :- number(X).
'$has_type'(compound, X) :- compound(X).
'$has_type'(ground, X) :- ground(X).
'$has_type'(acyclic, _).
'$has_type'(boolean, X) :- (X == true ; X == false), !.
'$has_type'(list, X) :- is_list(X).
'$has_type'(proper_list, X) :- is_list(X).
'$has_type'(list_or_partial_list, X) :- '$skip_list'(X, T), (var(T) ; T == []), !.
'$has_type'(string, X) :- string(X).
'$has_type'(text, X) :- (atom(X) ; string(X) ; '$is_chars'(X) ; '$is_codes'(X)), !.
'$has_type'(chars, X) :- '$is_chars'(X).
'$has_type'(codes, X) :- '$is_codes'(X).
'$has_type'(positive_integer, X) :- integer(X), X >= 1.
'$has_type'(nonneg, X) :- integer(X), X >= 0.
'$has_type'(oneof(L), X) :- memberchk(X, L).
'$has_type'(between(L, H), X) :-
    (   integer(L), integer(H)
    ->  integer(X), X >= L, X =< H
    ;   number(X), X >= L, X =< H
    ).

'$is_chars'(X) :- is_list(X), '$all_chars'(X).
'$all_chars'([]).
'$all_chars'([C|Cs]) :- atom(C), atom_length(C, 1), '$all_chars'(Cs).
'$is_codes'(X) :- is_list(X), '$all_codes'(X).
'$all_codes'([]).
'$all_codes'([C|Cs]) :- integer(C), C >= 0, C =< 0x10ffff, '$all_codes'(Cs).

% '$skip_list'(@List, -Tail): Tail is what remains after the list cells.
'$skip_list'(L, T) :-
    (   nonvar(L), L = [_|R]
    ->  '$skip_list'(R, T)
    ;   T = L
    ).

'$must_be_list'(X) :-
    '$skip_list'(X, T),
    (   T == []
    ->  true
    ;   var(T)
    ->  throw(error(instantiation_error, _))
    ;   throw(error(type_error(list, X), _))
    ).

'$must_be_integer'(X) :-
    (   integer(X)
    ->  true
    ;   var(X)
    ->  throw(error(instantiation_error, _))
    ;   throw(error(type_error(integer, X), _))
    ).

is_of_type(Type, X) :-
    '$has_type'(Type, X).
