% SPDX-License-Identifier: MIT
% bagof/3 and setof/3 (ISO 8.10.2, 8.10.3) over findall/3 and keysort/2, as
% the classic DEC-10 library does, plus aggregate_all/3 (SWI's library(aggregate)).
% Free variables of Goal not in Template and not bound by V^ form the witness;
% one solution per distinct witness (up to variance), witnesses in standard order.

bagof(Templ, Goal0, List) :-
    '$bags_split'(Goal0, Templ, Goal, Witness),
    (   Witness == []
    ->  findall(Templ, Goal, List0),
        List0 \== [],
        List = List0
    ;   W =.. [v|Witness],
        findall(W-Templ, Goal, Pairs),
        Pairs \== [],
        '$bags_groups'(Pairs, W, List)
    ).

setof(Templ, Goal0, Set) :-
    '$bags_split'(Goal0, Templ, Goal, Witness),
    (   Witness == []
    ->  findall(Templ, Goal, List0),
        List0 \== [],
        sort(List0, Set)
    ;   W =.. [v|Witness],
        findall(W-Templ, Goal, Pairs),
        Pairs \== [],
        '$bags_groups'(Pairs, W, List),
        sort(List, Set)
    ).

% '$bags_split'(+Goal0, +Templ, -Goal, -Witness): strips V^ and computes the
% free variables of Goal0 with respect to Templ^V.
'$bags_split'(Goal0, Templ, Goal, Witness) :-
    '$bags_strip'(Goal0, Goal, Ex),
    term_variables(Goal, GoalVars),
    term_variables(Templ-Ex, Bound),
    '$bags_free'(GoalVars, Bound, Witness).

'$bags_strip'(G, G, []) :-
    var(G),
    !.
'$bags_strip'(V^G0, G, [V|Ex]) :-
    !,
    '$bags_strip'(G0, G, Ex).
'$bags_strip'(G, G, []).

'$bags_free'([], _, []).
'$bags_free'([V|Vs], Bound, Free) :-
    (   '$bags_var_in'(Bound, V)
    ->  Free = Free1
    ;   Free = [V|Free1]
    ),
    '$bags_free'(Vs, Bound, Free1).

'$bags_var_in'([B|Bs], V) :-
    (   B == V
    ->  true
    ;   '$bags_var_in'(Bs, V)
    ).

% '$bags_groups'(+Pairs, ?W, -List): enumerates the groups of Pairs whose
% witnesses are variants, unifying W with the group's witness.
% Ground witnesses are grouped after a stable keysort (groups in standard
% order, as SWI); otherwise variants are collected in order of appearance,
% since sorting would reorder the members of one group by variable age.
'$bags_groups'(Pairs, W, List) :-
    (   '$bags_ground_keys'(Pairs)
    ->  keysort(Pairs, Sorted),
        '$bags_ground_groups'(Sorted, W, List)
    ;   '$bags_variant_groups'(Pairs, W, List)
    ).

'$bags_ground_keys'([]).
'$bags_ground_keys'([K-_|T]) :-
    ground(K),
    '$bags_ground_keys'(T).

'$bags_ground_groups'([K-T|Rest], W, List) :-
    '$bags_same_key'(Rest, K, Ts, Rest1),
    (   Rest1 == []
    ->  W = K,
        List = [T|Ts]
    ;   (   W = K,
            List = [T|Ts]
        ;   '$bags_ground_groups'(Rest1, W, List)
        )
    ).

'$bags_same_key'([K1-T|Rest], K, [T|Ts], Rest1) :-
    K1 == K,
    !,
    '$bags_same_key'(Rest, K, Ts, Rest1).
'$bags_same_key'(Rest, _, [], Rest).

'$bags_variant_groups'([K-T|Rest], W, List) :-
    '$bags_pick_variants'(Rest, K, Ks, Ts, Rest1),
    (   Rest1 == []
    ->  '$bags_unify_all'([K|Ks], W),
        List = [T|Ts]
    ;   (   '$bags_unify_all'([K|Ks], W),
            List = [T|Ts]
        ;   '$bags_variant_groups'(Rest1, W, List)
        )
    ).

'$bags_pick_variants'([], _, [], [], []).
'$bags_pick_variants'([K1-T|Rest], K, Ks, Ts, Others) :-
    (   '$bags_variant'(K1, K)
    ->  Ks = [K1|Ks1], Ts = [T|Ts1], Others = Others1
    ;   Ks = Ks1, Ts = Ts1, Others = [K1-T|Others1]
    ),
    '$bags_pick_variants'(Rest, K, Ks1, Ts1, Others1).

'$bags_unify_all'([], _).
'$bags_unify_all'([K|Ks], K) :-
    '$bags_unify_all'(Ks, K).

% Variance without =@=: each is an instance of the other.
'$bags_variant'(A, B) :-
    '$bags_subsumes'(A, B),
    '$bags_subsumes'(B, A).

% General subsumes Specific when unifying them binds no variable of Specific.
'$bags_subsumes'(General, Specific) :-
    \+ \+ ( term_variables(Specific, SV0),
            General = Specific,
            term_variables(SV0, SV1),
            SV1 == SV0
          ).

% aggregate_all(+Spec, :Goal, -Result): count, count(T), sum(E), max(E),
% min(E), max(E, W), min(E, W), bag(T), set(T) over all solutions of Goal.
% max/min fail when Goal has no solution; sum and count give 0. The values
% of sum/max/min are evaluated (sum(X*2) is allowed), as in SWI-Prolog.
aggregate_all(Spec, _, _) :-
    var(Spec),
    !,
    throw(error(instantiation_error, context(aggregate_all/3, _))).
% count, sum, max and min run in constant memory: the running value is kept
% with nb_setarg/3 in a state term while Goal is backtracked into.
aggregate_all(count, Goal, Count) :-
    !,
    State = count(0),
    (   call(Goal),
        arg(1, State, C0),
        C is C0 + 1,
        nb_setarg(1, State, C),
        fail
    ;   arg(1, State, Count)
    ).
aggregate_all(count(_), Goal, Count) :-
    !,
    aggregate_all(count, Goal, Count).
aggregate_all(sum(E), Goal, Sum) :-
    !,
    State = sum(0),
    (   call(Goal),
        arg(1, State, S0),
        S is S0 + E,
        nb_setarg(1, State, S),
        fail
    ;   arg(1, State, Sum)
    ).
aggregate_all(max(E), Goal, Max) :-
    !,
    '$aggr_extreme'(max, E, Goal, Max).
aggregate_all(min(E), Goal, Min) :-
    !,
    '$aggr_extreme'(min, E, Goal, Min).
aggregate_all(max(E, W), Goal, max(Max, Witness)) :-
    !,
    findall(E-W, Goal, [H|T]),
    '$aggr_max_pair'(T, H, Max-Witness).
aggregate_all(min(E, W), Goal, min(Min, Witness)) :-
    !,
    findall(E-W, Goal, [H|T]),
    '$aggr_min_pair'(T, H, Min-Witness).
aggregate_all(bag(T), Goal, Bag) :-
    !,
    findall(T, Goal, Bag).
aggregate_all(set(T), Goal, Set) :-
    !,
    findall(T, Goal, Bag),
    sort(Bag, Set).
aggregate_all(Spec, _, _) :-
    throw(error(domain_error(aggregate_spec, Spec), context(aggregate_all/3, _))).

% '$aggr_extreme'(+Op, +E, :Goal, -Result): Op (max or min) over the values
% of E, failing when Goal has no solution.
'$aggr_extreme'(Op, E, Goal, Result) :-
    State = extreme(none),
    (   call(Goal),
        arg(1, State, M0),
        (   M0 == none
        ->  M is E
        ;   F =.. [Op, M0, E],
            M is F
        ),
        nb_setarg(1, State, M),
        fail
    ;   arg(1, State, Result),
        Result \== none
    ).

'$aggr_max_pair'([], E-W, E-W) :-
    '$aggr_number'(E).
'$aggr_max_pair'([E-W|T], E0-W0, R) :-
    '$aggr_number'(E0),
    (   E > E0
    ->  '$aggr_max_pair'(T, E-W, R)
    ;   '$aggr_max_pair'(T, E0-W0, R)
    ).

'$aggr_min_pair'([], E-W, E-W) :-
    '$aggr_number'(E).
'$aggr_min_pair'([E-W|T], E0-W0, R) :-
    '$aggr_number'(E0),
    (   E < E0
    ->  '$aggr_min_pair'(T, E-W, R)
    ;   '$aggr_min_pair'(T, E0-W0, R)
    ).

'$aggr_number'(E) :-
    (   number(E)
    ->  true
    ;   throw(error(type_error(number, E), context(aggregate_all/3, _)))
    ).
