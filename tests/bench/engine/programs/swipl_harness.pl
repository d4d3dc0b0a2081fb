% Runs one benchmark program under swipl the same way the somkb driver runs
% it under the somkb engine: bench_setup(Size) once, then bench_run(Size, R)
% Reps times. Prints "setup MS", "run MS" per repetition, "result R" and
% "rss_kb_delta KB" (resident set growth across the setup and load).
:- initialization(main, main).

main :-
    current_prolog_flag(argv, Argv),
    append(_, [File, SizeA, RepsA], Argv),
    atom_number(SizeA, Size),
    atom_number(RepsA, Reps),
    rss_kb(Rss0),
    get_time(T0),
    load_files(File, [silent(true)]),
    bench_setup(Size),
    get_time(T1),
    rss_kb(Rss1),
    SetupMs is (T1 - T0) * 1000,
    format("setup ~6f~n", [SetupMs]),
    Delta is Rss1 - Rss0,
    format("rss_kb_delta ~d~n", [Delta]),
    forall(between(1, Reps, _),
           ( garbage_collect,
             get_time(A),
             bench_run(Size, R),
             get_time(B),
             Ms is (B - A) * 1000,
             format("run ~6f~n", [Ms]),
             nb_setval(bench_result, R)
           )),
    nb_getval(bench_result, Res),
    format("result ~q~n", [Res]).

rss_kb(Kb) :-
    setup_call_cleanup(open('/proc/self/statm', read, In),
                       read_codes(In, Codes),
                       close(In)),
    split_string(Codes, " ", "", [_, RssPages|_]),
    number_string(P, RssPages),
    Kb is P * 4.

read_codes(In, Codes) :-
    get_code(In, C),
    (   C < 0
    ->  Codes = []
    ;   Codes = [C|Rest],
        read_codes(In, Rest)
    ).
