% SPDX-License-Identifier: BSD-3-Clause
%
% library(assoc): key-value maps as AVL trees. The empty map is t, as in
% SWI-Prolog (is_assoc/1 knows it); a node is t(Key, Value, Balance, Left,
% Right) with Balance '<' (right subtree taller), '=' or '>' (left taller).
% Keys are ordered by compare/3.

empty_assoc(t).

'$assoc'(A) :-
    (   var(A) -> throw(error(instantiation_error, _))
    ;   A == t -> true
    ;   functor(A, t, 5) -> true
    ;   throw(error(type_error(assoc, A), _))
    ).

% get_assoc(+Key, +Assoc, -Value)
get_assoc(Key, Assoc, Value) :-
    '$assoc'(Assoc),
    '$assoc_get'(Assoc, Key, Value).

'$assoc_get'(t(K, V, _, L, R), Key, Value) :-
    compare(Order, Key, K),
    '$assoc_get'(Order, Key, Value, V, L, R).
'$assoc_get'(=, _, Value, Value, _, _).
'$assoc_get'(<, Key, Value, _, L, _) :- '$assoc_get'(L, Key, Value).
'$assoc_get'(>, Key, Value, _, _, R) :- '$assoc_get'(R, Key, Value).

% put_assoc(+Key, +Assoc0, +Value, -Assoc): Assoc is Assoc0 with Key-Value
% (replacing Key's old value).
put_assoc(Key, A0, Value, A) :-
    '$assoc'(A0),
    '$assoc_put'(A0, Key, Value, A, _).

% '$assoc_put'(+T0, +Key, +Value, -T, -Grew): Grew is yes if T is taller.
'$assoc_put'(t, Key, Val, t(Key, Val, =, t, t), yes).
'$assoc_put'(t(K, V, B, L, R), Key, Val, New, Grew) :-
    compare(Order, Key, K),
    '$assoc_put'(Order, K, V, B, L, R, Key, Val, New, Grew).

'$assoc_put'(=, K, _, B, L, R, _, Val, t(K, Val, B, L, R), no).
'$assoc_put'(<, K, V, B, L, R, Key, Val, New, Grew) :-
    '$assoc_put'(L, Key, Val, L1, LGrew),
    (   LGrew == yes
    ->  '$assoc_left_grew'(B, K, V, L1, R, New, Grew)
    ;   New = t(K, V, B, L1, R), Grew = no
    ).
'$assoc_put'(>, K, V, B, L, R, Key, Val, New, Grew) :-
    '$assoc_put'(R, Key, Val, R1, RGrew),
    (   RGrew == yes
    ->  '$assoc_right_grew'(B, K, V, L, R1, New, Grew)
    ;   New = t(K, V, B, L, R1), Grew = no
    ).

'$assoc_left_grew'(=, K, V, L, R, t(K, V, >, L, R), yes).
'$assoc_left_grew'(<, K, V, L, R, t(K, V, =, L, R), no).
'$assoc_left_grew'(>, K, V, t(LK, LV, LB, LL, LR), R, New, no) :-
    (   LB == (>)
    ->  New = t(LK, LV, =, LL, t(K, V, =, LR, R))
    ;   LR = t(MK, MV, MB, ML, MR),
        '$assoc_split'(MB, B1, B2),
        New = t(MK, MV, =, t(LK, LV, B1, LL, ML), t(K, V, B2, MR, R))
    ).

'$assoc_right_grew'(=, K, V, L, R, t(K, V, <, L, R), yes).
'$assoc_right_grew'(>, K, V, L, R, t(K, V, =, L, R), no).
'$assoc_right_grew'(<, K, V, L, t(RK, RV, RB, RL, RR), New, no) :-
    (   RB == (<)
    ->  New = t(RK, RV, =, t(K, V, =, L, RL), RR)
    ;   RL = t(MK, MV, MB, ML, MR),
        '$assoc_split'(MB, B1, B2),
        New = t(MK, MV, =, t(K, V, B1, L, ML), t(RK, RV, B2, MR, RR))
    ).

% The balances of the two new children after a double rotation around a
% middle node of balance MB.
'$assoc_split'(=, =, =).
'$assoc_split'(>, =, <).
'$assoc_split'(<, >, =).

% list_to_assoc(+Pairs, -Assoc): Pairs is a list of Key-Value with unique
% keys (else domain_error(unique_key_pairs, Pairs)).
list_to_assoc(Pairs, Assoc) :-
    must_be(list, Pairs),
    '$assoc_pairs'(Pairs, Pairs, t, Assoc).

'$assoc_pairs'([], _, A, A).
'$assoc_pairs'([P|Ps], All, A0, A) :-
    (   nonvar(P), P = K-V
    ->  true
    ;   throw(error(type_error(pair, P), context(list_to_assoc/2, _)))
    ),
    (   '$assoc_get'(A0, K, _)
    ->  throw(error(domain_error(unique_key_pairs, All), context(list_to_assoc/2, _)))
    ;   '$assoc_put'(A0, K, V, A1, _)
    ),
    '$assoc_pairs'(Ps, All, A1, A).

% assoc_to_list(+Assoc, -Pairs): Key-Value pairs in key order.
assoc_to_list(Assoc, Pairs) :-
    '$assoc'(Assoc),
    '$assoc_list'(Assoc, Pairs, []).
'$assoc_list'(t, L, L).
'$assoc_list'(t(K, V, _, L, R), List, Tail) :-
    '$assoc_list'(L, List, [K-V|M]),
    '$assoc_list'(R, M, Tail).

assoc_to_keys(Assoc, Keys) :-
    assoc_to_list(Assoc, Pairs),
    pairs_keys(Pairs, Keys).

assoc_to_values(Assoc, Values) :-
    assoc_to_list(Assoc, Pairs),
    pairs_values(Pairs, Values).

% max_assoc/3, min_assoc/3: the greatest and least key and its value.
max_assoc(Assoc, K, V) :-
    '$assoc'(Assoc),
    '$assoc_max'(Assoc, K, V).
'$assoc_max'(t(K0, V0, _, _, R), K, V) :-
    (   R == t -> K = K0, V = V0 ; '$assoc_max'(R, K, V) ).
min_assoc(Assoc, K, V) :-
    '$assoc'(Assoc),
    '$assoc_min'(Assoc, K, V).
'$assoc_min'(t(K0, V0, _, L, _), K, V) :-
    (   L == t -> K = K0, V = V0 ; '$assoc_min'(L, K, V) ).
