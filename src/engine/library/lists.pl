% SPDX-License-Identifier: MIT
% List predicates of the somkb engine (the names, argument orders and errors
% of SWI-Prolog's library(lists)), consulted into every engine at creation.
% msort/2, sort/2, sort/4 and keysort/2 are C++ builtins (sort.cc), length/2
% is the core's; '$sum_numbers'/2 and friends are C++ fast paths (lists.cc).

append([], L, L).
append([H|T], L, [H|R]) :-
    append(T, L, R).

% append(+ListOfLists, ?List): concatenates a list of lists.
append(ListOfLists, List) :-
    '$must_be_list'(ListOfLists),
    '$append_'(ListOfLists, List).

'$append_'([], []).
'$append_'([L|Ls], As) :-
    append(L, Ws, As),
    '$append_'(Ls, Ws).

% member/2 leaves no choicepoint after the last element (as SWI).
member(X, [H|T]) :-
    '$member_'(T, X, H).

'$member_'(_, X, X).
'$member_'([H|T], X, _) :-
    '$member_'(T, X, H).

memberchk(X, L) :-
    member(X, L),
    !.

reverse(L, R) :-
    '$reverse_'(L, [], R).

'$reverse_'([], A, A).
'$reverse_'([H|T], A, R) :-
    '$reverse_'(T, [H|A], R).

nth0(I, L, E) :-
    '$nth_'(I, 0, L, E).

nth1(I, L, E) :-
    '$nth_'(I, 1, L, E).

'$nth_'(I, Base, L, E) :-
    integer(I),
    !,
    I >= Base,
    Skip is I - Base,
    '$nth_det'(Skip, L, E).
'$nth_'(I, Base, L, E) :-
    var(I),
    !,
    '$nth_gen'(L, E, Base, I).
'$nth_'(I, _, _, _) :-
    throw(error(type_error(integer, I), context(nth0/3, _))).

'$nth_det'(0, [E|_], E) :-
    !.
'$nth_det'(N, [_|T], E) :-
    N1 is N - 1,
    '$nth_det'(N1, T, E).

'$nth_gen'([E|_], E, B, B).
'$nth_gen'([_|T], E, B0, B) :-
    B1 is B0 + 1,
    '$nth_gen'(T, E, B1, B).

% nth0(?N, ?List, ?Elem, ?Rest) and nth1/4: Rest is List without Elem.
nth0(I, L, E, R) :-
    integer(I),
    !,
    I >= 0,
    '$nth_del'(I, L, E, R).
nth0(I, L, E, R) :-
    var(I),
    !,
    '$nth_gen_del'(L, E, R, 0, I).
nth0(I, _, _, _) :-
    throw(error(type_error(integer, I), context(nth0/4, _))).

nth1(I, L, E, R) :-
    integer(I),
    !,
    I0 is I - 1,
    nth0(I0, L, E, R).
nth1(I, L, E, R) :-
    var(I),
    !,
    nth0(I0, L, E, R),
    I is I0 + 1.
nth1(I, _, _, _) :-
    throw(error(type_error(integer, I), context(nth1/4, _))).

'$nth_del'(0, [E|R], E, R) :-
    !.
'$nth_del'(N, [H|T], E, [H|R]) :-
    N1 is N - 1,
    '$nth_del'(N1, T, E, R).

'$nth_gen_del'([E|R], E, R, B, B).
'$nth_gen_del'([H|T], E, [H|R], B0, B) :-
    B1 is B0 + 1,
    '$nth_gen_del'(T, E, R, B1, B).

last([X|Xs], Last) :-
    '$last_'(Xs, X, Last).

'$last_'([], Last, Last).
'$last_'([X|Xs], _, Last) :-
    '$last_'(Xs, X, Last).

nextto(X, Y, [X,Y|_]).
nextto(X, Y, [_|T]) :-
    nextto(X, Y, T).

select(X, [X|T], T).
select(X, [H|T], [H|R]) :-
    select(X, T, R).

selectchk(X, L, R) :-
    select(X, L, R),
    !.

% select(?X, ?Xs, ?Y, ?Ys): Ys is Xs with one X replaced by Y.
select(X, Xs, Y, Ys) :-
    '$select4_'(Xs, X, Y, Ys).

'$select4_'([X|T], X, Y, [Y|T]).
'$select4_'([H|T], X, Y, [H|T2]) :-
    '$select4_'(T, X, Y, T2).

delete([], _, []).
delete([H|T], X, R) :-
    (   H \= X
    ->  R = [H|R1]
    ;   R = R1
    ),
    delete(T, X, R1).

subtract([], _, []).
subtract([H|T], L, R) :-
    (   memberchk(H, L)
    ->  R = R1
    ;   R = [H|R1]
    ),
    subtract(T, L, R1).

intersection([], _, []).
intersection([H|T], L, R) :-
    (   memberchk(H, L)
    ->  R = [H|R1]
    ;   R = R1
    ),
    intersection(T, L, R1).

union([], L, L).
union([H|T], L, R) :-
    (   memberchk(H, L)
    ->  R = R1
    ;   R = [H|R1]
    ),
    union(T, L, R1).

permutation(Xs, Ys) :-
    '$skel_same_length'(Xs, Ys),
    '$perm_'(Xs, Ys).

'$skel_same_length'(Xs, Ys) :-
    (   is_list(Xs)
    ->  length(Xs, N), length(Ys, N)
    ;   is_list(Ys)
    ->  length(Ys, N), length(Xs, N)
    ;   true
    ).

'$perm_'([], []).
'$perm_'(L, [X|Xs]) :-
    select(X, L, R),
    '$perm_'(R, Xs).

flatten(List, Flat) :-
    '$flatten_'(List, [], Flat0),
    !,
    Flat = Flat0.

'$flatten_'(Var, Tl, [Var|Tl]) :-
    var(Var),
    !.
'$flatten_'([], Tl, Tl) :-
    !.
'$flatten_'([H|T], Tl, L) :-
    !,
    '$flatten_'(H, FT, L),
    '$flatten_'(T, Tl, FT).
'$flatten_'(A, Tl, [A|Tl]).

% list_to_set(+List, -Set): removes duplicates (by ==), keeping first occurrences.
list_to_set(List, Set) :-
    '$must_be_list'(List),
    '$number_list'(List, 1, Numbered),
    keysort(Numbered, ByElem),
    '$remove_dup_keys'(ByElem, Unique),
    '$swap_pairs'(Unique, ByIndex0),
    keysort(ByIndex0, ByIndex),
    '$pairs_values'(ByIndex, Set).

'$number_list'([], _, []).
'$number_list'([H|T], N, [H-N|R]) :-
    N1 is N + 1,
    '$number_list'(T, N1, R).

'$remove_dup_keys'([], []).
'$remove_dup_keys'([K-V|T], [K-V|R]) :-
    '$skip_key'(T, K, T1),
    '$remove_dup_keys'(T1, R).

'$skip_key'([K1-_|T], K, R) :-
    K1 == K,
    !,
    '$skip_key'(T, K, R).
'$skip_key'(L, _, L).

'$swap_pairs'([], []).
'$swap_pairs'([K-V|T], [V-K|R]) :-
    '$swap_pairs'(T, R).

'$pairs_values'([], []).
'$pairs_values'([_-V|T], [V|R]) :-
    '$pairs_values'(T, R).

is_set(Set) :-
    is_list(Set),
    length(Set, N),
    sort(Set, Sorted),
    length(Sorted, N).

sum_list(Xs, Sum) :-
    (   '$sum_numbers'(Xs, Sum0)
    ->  Sum = Sum0
    ;   '$sum_list_'(Xs, 0, Sum)
    ).

'$sum_list_'([], Sum, Sum).
'$sum_list_'([X|Xs], Sum0, Sum) :-
    Sum1 is Sum0 + X,
    '$sum_list_'(Xs, Sum1, Sum).

sumlist(Xs, Sum) :-
    sum_list(Xs, Sum).

max_list(Xs, Max) :-
    (   '$max_numbers'(Xs, Max0)
    ->  Max = Max0
    ;   '$extreme_list'(Xs, max, Max)
    ).

min_list(Xs, Min) :-
    (   '$min_numbers'(Xs, Min0)
    ->  Min = Min0
    ;   '$extreme_list'(Xs, min, Min)
    ).

% '$extreme_list'(+List, +Op, -Value): Op (max or min) of evaluated elements.
'$extreme_list'([H|T], Op, Value) :-
    V0 is H,
    '$extreme_list_'(T, Op, V0, Value).

'$extreme_list_'([], _, Value, Value).
'$extreme_list_'([H|T], Op, V0, Value) :-
    F =.. [Op, V0, H],
    V1 is F,
    '$extreme_list_'(T, Op, V1, Value).

% max_member/2, min_member/2: largest/smallest element by the standard order.
max_member(Max, [H|T]) :-
    '$max_member_'(T, H, Max).

'$max_member_'([], Max, Max).
'$max_member_'([H|T], Max0, Max) :-
    (   H @=< Max0
    ->  '$max_member_'(T, Max0, Max)
    ;   '$max_member_'(T, H, Max)
    ).

min_member(Min, [H|T]) :-
    '$min_member_'(T, H, Min).

'$min_member_'([], Min, Min).
'$min_member_'([H|T], Min0, Min) :-
    (   H @>= Min0
    ->  '$min_member_'(T, Min0, Min)
    ;   '$min_member_'(T, H, Min)
    ).

numlist(L, H, R) :-
    '$must_be_integer'(L),
    '$must_be_integer'(H),
    L =< H,
    '$numlist_'(L, H, R).

'$numlist_'(H, H, R) :-
    !,
    R = [H].
'$numlist_'(L, H, [L|T]) :-
    L1 is L + 1,
    '$numlist_'(L1, H, T).

pairs_keys_values([], [], []).
pairs_keys_values([K-V|T], [K|Ks], [V|Vs]) :-
    pairs_keys_values(T, Ks, Vs).

pairs_keys([], []).
pairs_keys([K-_|T], [K|Ks]) :-
    pairs_keys(T, Ks).

pairs_values([], []).
pairs_values([_-V|T], [V|Vs]) :-
    pairs_values(T, Vs).

proper_length(List, Length) :-
    is_list(List),
    length(List, Length).

list_to_ord_set(List, Set) :-
    sort(List, Set).

% predsort(:Pred, +List, -Sorted): sorts with call(Pred, Order, A, B),
% Order one of <, >, =; elements comparing = are dropped (as SWI).
predsort(P, L, Sorted) :-
    length(L, N),
    (   N =:= 0
    ->  Sorted = []
    ;   '$predsort'(P, N, L, _, Sorted1),
        !,
        Sorted = Sorted1
    ).

'$predsort'(P, 2, [X1,X2|L], L, R) :-
    !,
    call(P, Delta, X1, X2),
    '$psort2'(Delta, X1, X2, R).
'$predsort'(_, 1, [X|L], L, [X]) :-
    !.
'$predsort'(_, 0, L, L, []) :-
    !.
'$predsort'(P, N, L1, L3, R) :-
    N1 is N // 2,
    plus(N1, N2, N),
    '$predsort'(P, N1, L1, L2, R1),
    '$predsort'(P, N2, L2, L3, R2),
    '$predmerge'(P, R1, R2, R).

'$psort2'(<, X1, X2, [X1,X2]).
'$psort2'(=, X1, _, [X1]).
'$psort2'(>, X1, X2, [X2,X1]).

'$predmerge'(_, [], R, R) :-
    !.
'$predmerge'(_, R, [], R) :-
    !.
'$predmerge'(P, [H1|T1], [H2|T2], Result) :-
    call(P, Delta, H1, H2),
    !,
    '$predmerge_'(Delta, P, H1, H2, T1, T2, Result).

'$predmerge_'(<, P, H1, H2, T1, T2, [H1|R]) :-
    '$predmerge'(P, T1, [H2|T2], R).
'$predmerge_'(=, P, H1, _, T1, T2, [H1|R]) :-
    '$predmerge'(P, T1, T2, R).
'$predmerge_'(>, P, H1, H2, T1, T2, [H2|R]) :-
    '$predmerge'(P, [H1|T1], T2, R).
