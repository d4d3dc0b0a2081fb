% SPDX-License-Identifier: BSD-3-Clause
%
% The peer of somkb's reason benchmark: the paper query and the all-pairs
% in_ContGeneric query, with KnowRob-style rules written for plain SWI-Prolog
% (no semweb: Debian's swi-prolog-core lacks it) over t(S, P, O) facts that
% tests/bench/reason/reason_bench writes from the same generated kitchen.
% The rules follow KnowRob hydro's comp_spatial (axis-aligned boxes grown by
% 0.05 m) with the correct object_detection (start(D) =< T < next start).
%
% Usage: swipl -q bench_reason.pl FACTS ITERATIONS ALL_PAIRS(0|1)
% (FACTS must not end in .pl: swipl would consult it as a second script).
% Prints: paper_us P50 P99 SOLUTIONS / allpairs_ms MS PAIRS
:- initialization(main, main).

ko(Local, Iri) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', Local, Iri).

num(literal(type(_, V)), N) :- !, atom_number(V, N).
num(literal(V), N) :- atom_number(V, N).

start(D, S) :-
    ko(startTime, P), t(D, P, TP),
    sub_atom(TP, B, 10, _, timepoint_), From is B + 10,
    sub_atom(TP, From, _, 0, A), atom_number(A, S).

object_detection(Obj, T, D) :-
    ko(objectActedOn, P),
    t(D, P, Obj), start(D, S), S =< T,
    \+ ( t(D2, P, Obj), D2 \== D, start(D2, S2), S2 =< T, S2 > S ).

position(D, X, Y, Z) :-
    ko(eventOccursAt, E), t(D, E, M),
    ko(m03, P0), t(M, P0, LX), num(LX, X),
    ko(m13, P1), t(M, P1, LY), num(LY, Y),
    ko(m23, P2), t(M, P2, LZ), num(LZ, Z).

dims(O, Dp, W, H) :-
    ko(depthOfObject, PD), t(O, PD, LD), num(LD, Dp),
    ko(widthOfObject, PW), t(O, PW, LW), num(LW, W),
    ko(heightOfObject, PH), t(O, PH, LH), num(LH, H).

perceived(O) :- ko(objectActedOn, P), t(_, P, O).

holds(in_ContGeneric(I, O), T) :-
    ( nonvar(I) -> true ; setof(X, perceived(X), Xs), member(I, Xs) ),
    object_detection(I, T, DI), dims(I, ID, IW, IH), position(DI, IX, IY, IZ),
    ( nonvar(O) -> true ; setof(X, perceived(X), Os), member(O, Os) ),
    O \== I,
    object_detection(O, T, DO), dims(O, OD, OW, OH), position(DO, OX, OY, OZ),
    IX - 0.5*ID >= OX - 0.5*OD - 0.05, IX + 0.5*ID =< OX + 0.5*OD + 0.05,
    IY - 0.5*IW >= OY - 0.5*OW - 0.05, IY + 0.5*IW =< OY + 0.5*OW + 0.05,
    IZ - 0.5*IH >= OZ - 0.5*OH - 0.05, IZ + 0.5*IH =< OZ + 0.5*OH + 0.05.

rdf_triple(P, S, O) :- t(S, P, O).
rdf_triple(P, S, O) :- ko('in-ContGeneric', P), get_time(T), holds(in_ContGeneric(S, O), T).

paper(B, Traj, Points) :-
    ko('in-ContGeneric', In), ko('Cup67', Cup),
    ko(openingTrajectory, OT), ko(pointOnTrajectory, PT),
    rdf_triple(In, Cup, B), t(B, OT, Traj), findall(P, t(Traj, PT, P), Points).

time_paper(Us, N) :-
    get_time(T0), findall(B, paper(B, _, _), Bs), get_time(T1),
    length(Bs, N), Us is (T1 - T0) * 1.0e6.

percentile(Sorted, Q, V) :-
    length(Sorted, L), I is min(L - 1, floor(Q * L)), nth0(I, Sorted, V).

main :-
    current_prolog_flag(argv, [Facts, ItA, AllA | _]),
    atom_number(ItA, It), atom_number(AllA, All),
    load_files(Facts, [silent(true)]),
    time_paper(_, _),  % warm-up: lets swipl build its just-in-time indexes
    findall(Us-N, (between(1, It, _), time_paper(Us, N)), Runs),
    pairs_keys_values(Runs, Times, [Sols | _]),
    msort(Times, Sorted),
    percentile(Sorted, 0.5, P50), percentile(Sorted, 0.99, P99),
    format("paper_us ~4f ~4f ~d~n", [P50, P99, Sols]),
    (   All =:= 1
    ->  get_time(A0), findall(X-Y, holds(in_ContGeneric(X, Y), 1.0e12), L), get_time(A1),
        length(L, NP), Ms is (A1 - A0) * 1000,
        format("allpairs_ms ~4f ~d~n", [Ms, NP])
    ;   true
    ).
