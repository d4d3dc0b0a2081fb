% SPDX-License-Identifier: MIT
% Meta-predicates over lists (SWI-Prolog's library(apply)): maplist/2..7,
% foldl/4..7, include/3, exclude/3, partition/4,6.

maplist(G, L) :-
    '$maplist_'(L, G).

'$maplist_'([], _).
'$maplist_'([A|As], G) :-
    call(G, A),
    '$maplist_'(As, G).

maplist(G, L1, L2) :-
    '$maplist_'(L1, L2, G).

'$maplist_'([], [], _).
'$maplist_'([A|As], [B|Bs], G) :-
    call(G, A, B),
    '$maplist_'(As, Bs, G).

maplist(G, L1, L2, L3) :-
    '$maplist_'(L1, L2, L3, G).

'$maplist_'([], [], [], _).
'$maplist_'([A|As], [B|Bs], [C|Cs], G) :-
    call(G, A, B, C),
    '$maplist_'(As, Bs, Cs, G).

maplist(G, L1, L2, L3, L4) :-
    '$maplist_'(L1, L2, L3, L4, G).

'$maplist_'([], [], [], [], _).
'$maplist_'([A|As], [B|Bs], [C|Cs], [D|Ds], G) :-
    call(G, A, B, C, D),
    '$maplist_'(As, Bs, Cs, Ds, G).

maplist(G, L1, L2, L3, L4, L5) :-
    '$maplist_'(L1, L2, L3, L4, L5, G).

'$maplist_'([], [], [], [], [], _).
'$maplist_'([A|As], [B|Bs], [C|Cs], [D|Ds], [E|Es], G) :-
    call(G, A, B, C, D, E),
    '$maplist_'(As, Bs, Cs, Ds, Es, G).

foldl(G, L, V0, V) :-
    '$foldl_'(L, G, V0, V).

'$foldl_'([], _, V, V).
'$foldl_'([X|Xs], G, V0, V) :-
    call(G, X, V0, V1),
    '$foldl_'(Xs, G, V1, V).

foldl(G, L1, L2, V0, V) :-
    '$foldl_'(L1, L2, G, V0, V).

'$foldl_'([], [], _, V, V).
'$foldl_'([X|Xs], [Y|Ys], G, V0, V) :-
    call(G, X, Y, V0, V1),
    '$foldl_'(Xs, Ys, G, V1, V).

foldl(G, L1, L2, L3, V0, V) :-
    '$foldl_'(L1, L2, L3, G, V0, V).

'$foldl_'([], [], [], _, V, V).
'$foldl_'([X|Xs], [Y|Ys], [Z|Zs], G, V0, V) :-
    call(G, X, Y, Z, V0, V1),
    '$foldl_'(Xs, Ys, Zs, G, V1, V).

foldl(G, L1, L2, L3, L4, V0, V) :-
    '$foldl_'(L1, L2, L3, L4, G, V0, V).

'$foldl_'([], [], [], [], _, V, V).
'$foldl_'([X|Xs], [Y|Ys], [Z|Zs], [W|Ws], G, V0, V) :-
    call(G, X, Y, Z, W, V0, V1),
    '$foldl_'(Xs, Ys, Zs, Ws, G, V1, V).

include(P, L, R) :-
    '$include_'(L, P, R).

'$include_'([], _, []).
'$include_'([X|Xs], P, R) :-
    (   call(P, X)
    ->  R = [X|R1]
    ;   R = R1
    ),
    '$include_'(Xs, P, R1).

exclude(P, L, R) :-
    '$exclude_'(L, P, R).

'$exclude_'([], _, []).
'$exclude_'([X|Xs], P, R) :-
    (   call(P, X)
    ->  R = R1
    ;   R = [X|R1]
    ),
    '$exclude_'(Xs, P, R1).

partition(P, L, I, E) :-
    '$partition_'(L, P, I, E).

'$partition_'([], _, [], []).
'$partition_'([H|T], P, I, E) :-
    (   call(P, H)
    ->  I = [H|I1], E = E1
    ;   I = I1, E = [H|E1]
    ),
    '$partition_'(T, P, I1, E1).

% partition(:Pred, +List, -Less, -Equal, -Greater): call(Pred, X, Order)
% gives <, = or > for each element.
partition(P, L, Ls, Es, Gs) :-
    '$partition5_'(L, P, Ls, Es, Gs).

'$partition5_'([], _, [], [], []).
'$partition5_'([H|T], P, L, E, G) :-
    call(P, H, Diff),
    '$partition5_'(Diff, H, P, T, L, E, G).

'$partition5_'(<, H, P, T, [H|L], E, G) :-
    !,
    '$partition5_'(T, P, L, E, G).
'$partition5_'(=, H, P, T, L, [H|E], G) :-
    !,
    '$partition5_'(T, P, L, E, G).
'$partition5_'(>, H, P, T, L, E, [H|G]) :-
    !,
    '$partition5_'(T, P, L, E, G).
'$partition5_'(Diff, _, _, _, _, _, _) :-
    throw(error(domain_error(order, Diff), context(partition/5, _))).

% Lambda expressions of SWI-Prolog's library(yall): Params>>Body and
% Free/Params>>Body. The lambda is copied before each call, except for the
% variables of Free, so calls do not bind each other's variables.
'>>'(Ps, B) :-
    '$yall'(Ps, B, []).
'>>'(Ps, B, A1) :-
    '$yall'(Ps, B, [A1]).
'>>'(Ps, B, A1, A2) :-
    '$yall'(Ps, B, [A1,A2]).
'>>'(Ps, B, A1, A2, A3) :-
    '$yall'(Ps, B, [A1,A2,A3]).
'>>'(Ps, B, A1, A2, A3, A4) :-
    '$yall'(Ps, B, [A1,A2,A3,A4]).
'>>'(Ps, B, A1, A2, A3, A4, A5) :-
    '$yall'(Ps, B, [A1,A2,A3,A4,A5]).
'>>'(Ps, B, A1, A2, A3, A4, A5, A6) :-
    '$yall'(Ps, B, [A1,A2,A3,A4,A5,A6]).
'>>'(Ps, B, A1, A2, A3, A4, A5, A6, A7) :-
    '$yall'(Ps, B, [A1,A2,A3,A4,A5,A6,A7]).

'$yall'(Ps0, B0, Args) :-
    (   nonvar(Ps0), Ps0 = Free/Ps1
    ->  copy_term(Free/Ps1-B0, Free2/Ps-B),
        Free2 = Free
    ;   copy_term(Ps0-B0, Ps-B)
    ),
    '$yall_bind'(Ps, Args, Rest),
    (   Rest == []
    ->  call(B)
    ;   G =.. [call, B|Rest],
        call(G)
    ).

'$yall_bind'([], Rest, Rest) :-
    !.
'$yall_bind'([P|Ps], [A|As], Rest) :-
    !,
    P = A,
    '$yall_bind'(Ps, As, Rest).
'$yall_bind'(_, [], []).

% repeat/0: succeeds again on every backtracking.
repeat.
repeat :-
    repeat.

% subsumes_term(@General, @Specific) (ISO 8.2.4): Specific is an instance of
% General, tested without binding either.
subsumes_term(General, Specific) :-
    \+ \+ ( term_variables(Specific, SV0),
            unify_with_occurs_check(General, Specific),
            term_variables(SV0, SV1),
            SV1 == SV0
          ).
