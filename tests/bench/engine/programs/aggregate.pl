% A findall/sort/aggregate workload over Size asserted facts
% item(Id, Category, Value) with 100 categories: collect, msort, sort/4,
% keysort, and aggregate_all count/sum/max/bag/set per category.
:- dynamic(item/3).

bench_setup(N) :-
    retractall(item(_, _, _)),
    bench_items(N, 4242).

bench_items(0, _) :-
    !.
bench_items(K, S0) :-
    S is (S0 * 1103515245 + 12345) mod 2147483648,
    C is (S >> 8) mod 100,
    V is (S >> 3) mod 10007,
    assertz(item(K, C, V)),
    K1 is K - 1,
    bench_items(K1, S).

bench_run(_, R) :-
    findall(V, item(_, _, V), Vs),
    msort(Vs, Sorted),
    last(Sorted, Max0),
    sort(Vs, Uniq),
    length(Uniq, NUniq),
    findall(C-V, item(_, C, V), Pairs),
    keysort(Pairs, ByCat),
    length(ByCat, NPairs),
    sort(2, @>=, Pairs, ByValDesc),
    ByValDesc = [_-Top|_],
    aggregate_all(count, item(_, _, _), Count),
    aggregate_all(sum(V), item(_, _, V), Sum),
    aggregate_all(max(V), item(_, _, V), Max),
    bench_per_cat(0, 0, PerCat),
    aggregate_all(set(C), item(_, C, _), Cats),
    length(Cats, NCats),
    R = r(Max0, NUniq, NPairs, Top, Count, Sum, Max, PerCat, NCats).

bench_per_cat(100, A, A) :-
    !.
bench_per_cat(C, A0, A) :-
    aggregate_all(count, item(_, C, _), N),
    aggregate_all(bag(V), item(_, C, V), Bag),
    length(Bag, N),
    A1 is A0 + N * C,
    C1 is C + 1,
    bench_per_cat(C1, A1, A).
