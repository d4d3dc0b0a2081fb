% All 92 solutions of 8-queens (select-based generate and test), Size times.
bench_setup(_).

bench_run(N, R) :-
    bench_queens_loop(N, 0, R).

bench_queens_loop(0, R, R) :-
    !.
bench_queens_loop(N, _, R) :-
    findall(Qs, queens(8, Qs), All),
    length(All, Count),
    N1 is N - 1,
    bench_queens_loop(N1, Count, R).

queens(N, Qs) :-
    bench_range(1, N, Ns),
    queens(Ns, [], Qs).

queens([], Qs, Qs).
queens(Unplaced, Safe, Qs) :-
    sel(Unplaced, Unplaced1, Q),
    not_attack(Safe, Q, 1),
    queens(Unplaced1, [Q|Safe], Qs).

not_attack([], _, _).
not_attack([Y|Ys], X, N) :-
    X =\= Y + N,
    X =\= Y - N,
    N1 is N + 1,
    not_attack(Ys, X, N1).

sel([X|Xs], Xs, X).
sel([Y|Ys], [Y|Zs], X) :-
    sel(Ys, Zs, X).

bench_range(H, H, [H]) :-
    !.
bench_range(L, H, [L|T]) :-
    L1 is L + 1,
    bench_range(L1, H, T).
