% Tabled (left-recursive) transitive closure over a random graph of Size
% edges on Size/2 nodes, drawn by a fixed LCG so that every system sees the
% same graph. A run clears the tables and counts the nodes reachable from
% 20 start nodes.
:- dynamic(edge/2).
:- table path/2.

path(X, Y) :-
    path(X, Z),
    edge(Z, Y).
path(X, Y) :-
    edge(X, Y).

bench_setup(E) :-
    retractall(edge(_, _)),
    Nodes is max(2, E // 2),
    bench_edges(E, Nodes, 12345).

bench_edges(0, _, _) :-
    !.
bench_edges(K, Nodes, S0) :-
    S1 is (S0 * 1103515245 + 12345) mod 2147483648,
    S2 is (S1 * 1103515245 + 12345) mod 2147483648,
    A is (S1 >> 8) mod Nodes,
    B is (S2 >> 8) mod Nodes,
    assertz(edge(A, B)),
    K1 is K - 1,
    bench_edges(K1, Nodes, S2).

bench_run(_, R) :-
    abolish_all_tables,
    bench_sources(0, 20, 0, R).

bench_sources(I, I, R, R) :-
    !.
bench_sources(I, N, R0, R) :-
    findall(Y, path(I, Y), Ys),
    length(Ys, C),
    R1 is R0 + C,
    I1 is I + 1,
    bench_sources(I1, N, R1, R).
