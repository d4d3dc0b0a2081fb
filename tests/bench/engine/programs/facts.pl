% Lookups in a table of Size facts fact(I, J), consulted from the file the
% driver writes (fact(I, J) with J = (I * 7919) mod 1000003, so both arguments
% are selective). A run does min(100000, Size) lookups by the first and as many
% by the second argument, keys drawn by a fixed LCG.
bench_setup(_).

bench_run(Size, R) :-
    K is min(100000, Size),
    bench_lookup1(K, Size, 7, 0, R1),
    bench_lookup2(K, Size, 11, 0, R2),
    R = R1-R2.

bench_lookup1(0, _, _, R, R) :-
    !.
bench_lookup1(K, Size, S0, A0, R) :-
    S is (S0 * 1103515245 + 12345) mod 2147483648,
    I is (S >> 4) mod Size + 1,
    fact(I, J),
    A1 is (A0 + J) mod 1000000007,
    K1 is K - 1,
    bench_lookup1(K1, Size, S, A1, R).

bench_lookup2(0, _, _, R, R) :-
    !.
bench_lookup2(K, Size, S0, A0, R) :-
    S is (S0 * 1103515245 + 12345) mod 2147483648,
    I0 is (S >> 4) mod Size + 1,
    J is (I0 * 7919) mod 1000003,
    fact(I, J),
    A1 is (A0 + I) mod 1000000007,
    K1 is K - 1,
    bench_lookup2(K1, Size, S, A1, R).
