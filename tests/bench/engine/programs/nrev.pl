% Naive reverse of a 30-element list, repeated Size times (496 logical
% inferences per nrev30, the classic LIPS measure).
bench_setup(_).

bench_run(N, R) :-
    bench_range(1, 30, L),
    bench_loop(N, L),
    nrev(L, [R|_]).

bench_loop(0, _) :-
    !.
bench_loop(N, L) :-
    nrev(L, _),
    N1 is N - 1,
    bench_loop(N1, L).

bench_range(H, H, [H]) :-
    !.
bench_range(L, H, [L|T]) :-
    L1 is L + 1,
    bench_range(L1, H, T).

app([], L, L).
app([H|T], L, [H|R]) :-
    app(T, L, R).

nrev([], []).
nrev([H|T], R) :-
    nrev(T, RT),
    app(RT, [H], R).
