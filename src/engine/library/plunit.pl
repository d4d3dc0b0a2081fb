% SPDX-License-Identifier: BSD-3-Clause
%
% Unit tests in the style of SWI-Prolog's plunit: tests written between
% :- begin_tests(Unit) and :- end_tests(Unit) as test(Name) :- Body or
% test(Name, Options) :- Body. The consult loop stores each test as
% '$plunit_test'(Unit, Name, Options, Body) instead of defining test/1,2.
% Options: true, true(Cmp), Cmp (e.g. X == 1), fail (false), throws(Ball),
% error(E), nondet, blocked(Why), fixme(Why), setup(G), cleanup(G),
% condition(G), forall(Gen). run_tests/0,1 print a summary and record each
% outcome as '$plunit_result'(Unit, Name, Outcome), Outcome one of passed,
% failed(Why), blocked(Why), fixme(passed), fixme(failed(Why)).

:- dynamic('$plunit_test'/4).
:- dynamic('$plunit_unit'/2).
:- dynamic('$plunit_result'/3).

'$plunit_begin'(Unit, Options) :-
    (   '$plunit_unit'(Unit, _) -> true
    ;   assertz('$plunit_unit'(Unit, Options))
    ).

'$plunit_add'(Unit, Clause) :-
    (   Clause = (Head :- Body) -> true ; Head = Clause, Body = true ),
    (   Head = test(Name) -> Options = []
    ;   Head = test(Name, Options0),
        ( is_list(Options0) -> Options = Options0 ; Options = [Options0] )
    ),
    maplist('$plunit_option', Options, Options1),
    assertz('$plunit_test'(Unit, Name, Options1, Body)).

% Bare fixme and blocked, as some suites write them.
'$plunit_option'(O, O1) :- O == fixme, !, O1 = fixme(fixme).
'$plunit_option'(O, O1) :- O == blocked, !, O1 = blocked(blocked).
'$plunit_option'(O, O).

begin_tests(Unit) :- '$plunit_begin'(Unit, []).
begin_tests(Unit, Options) :- '$plunit_begin'(Unit, Options).
end_tests(_).

run_tests :- run_tests(all).

% run_tests(+Spec): all, a unit, Unit:Test or a list of those. Fails when a
% test failed (as SWI-Prolog 9 does).
run_tests(Spec) :-
    retractall('$plunit_result'(_, _, _)),
    '$plunit_units'(Spec, Selection),
    forall(member(Unit-Only, Selection), '$plunit_run_unit'(Unit, Only)),
    '$plunit_summary'(Failed),
    Failed =:= 0.

'$plunit_units'(all, Sel) :- !,
    findall(U-all, '$plunit_unit'(U, _), Sel).
'$plunit_units'([], []) :- !.
'$plunit_units'([S|Ss], Sel) :- !,
    '$plunit_units'(S, A), '$plunit_units'(Ss, B), append(A, B, Sel).
'$plunit_units'(Unit:Test, [Unit-[Test]]) :- !.
'$plunit_units'(Unit, [Unit-all]) :-
    (   '$plunit_unit'(Unit, _) -> true
    ;   throw(error(existence_error(unit_test, Unit), _))
    ).

'$plunit_run_unit'(Unit, Only) :-
    '$plunit_unit'(Unit, UOpts),
    (   memberchk(blocked(Why), UOpts)
    ->  forall('$plunit_test'(Unit, Name, _, _),
               assertz('$plunit_result'(Unit, Name, blocked(Why))))
    ;   memberchk(condition(C), UOpts), \+ catch(C, _, fail)
    ->  true
    ;   ( memberchk(setup(S), UOpts) -> '$plunit_once'(S) ; true ),
        forall(( '$plunit_test'(Unit, Name, Opts, Body),
                 ( Only == all -> true ; memberchk(Name, Only) ) ),
               '$plunit_run_test'(Unit, Name, Opts, Body)),
        ( memberchk(cleanup(Cl), UOpts) -> '$plunit_once'(Cl) ; true )
    ).

'$plunit_once'(G) :- catch(G, _, true), !.
'$plunit_once'(_).

'$plunit_run_test'(Unit, Name, Opts, _) :-
    memberchk(blocked(Why), Opts), !,
    assertz('$plunit_result'(Unit, Name, blocked(Why))).
'$plunit_run_test'(_, _, Opts, _) :-
    memberchk(condition(C), Opts), \+ catch(C, _, fail), !.
'$plunit_run_test'(Unit, Name, Opts, Body) :-
    memberchk(forall(Gen), Opts), !,
    forall(catch(Gen, _, fail), '$plunit_run_one'(Unit, Name, Opts, Body)).
'$plunit_run_test'(Unit, Name, Opts, Body) :-
    '$plunit_run_one'(Unit, Name, Opts, Body).

'$plunit_run_one'(Unit, Name, Opts, Body) :-
    (   memberchk(setup(S), Opts), \+ catch(S, _, fail)
    ->  Outcome = failed(setup_failed)
    ;   '$plunit_outcome'(Opts, Body, Outcome)
    ),
    ( memberchk(cleanup(Cl), Opts) -> '$plunit_once'(Cl) ; true ),
    (   memberchk(fixme(_), Opts)
    ->  ( Outcome == passed -> R = fixme(passed) ; R = fixme(Outcome) )
    ;   R = Outcome
    ),
    assertz('$plunit_result'(Unit, Name, R)),
    '$plunit_report'(Unit, Name, R).

% The outcome of Body under the expectation that Opts state.
'$plunit_outcome'(Opts, Body, Outcome) :-
    (   ( memberchk(fail, Opts) ; memberchk(false, Opts) )
    ->  ( catch(Body, E, true)
        ->  ( var(E) -> Outcome = failed(succeeded) ; Outcome = failed(raised(E)) )
        ;   Outcome = passed
        )
    ;   ( memberchk(throws(Ball), Opts) ; memberchk(error(Err), Opts), Ball = error(Err, _) )
    ->  ( catch((Body, Got = none), E, Got = ball(E))
        ->  ( Got = ball(E1)
            ->  ( subsumes_term(Ball, E1) -> Outcome = passed ; Outcome = failed(wrong_error(E1)) )
            ;   Outcome = failed(no_exception)
            )
        ;   Outcome = failed(failed)
        )
    ;   '$plunit_check'(Opts, Cmp),
        (   catch(Body, E, true)
        ->  (   nonvar(E) -> Outcome = failed(raised(E))
            ;   Cmp == true -> Outcome = passed
            ;   catch(Cmp, E2, true), var(E2) -> Outcome = passed
            ;   Outcome = failed(wrong_answer(Cmp))
            )
        ;   Outcome = failed(failed)
        )
    ).

'$plunit_check'(Opts, Cmp) :- memberchk(true(Cmp), Opts), !.
'$plunit_check'(Opts, Cmp) :- memberchk(all(Cmp), Opts), !.
'$plunit_check'(Opts, Cmp) :-
    member(Cmp, Opts), compound(Cmp), functor(Cmp, F, 2),
    memberchk(F, [==, =, =:=, =@=, \==, >, <, >=, =<]), !.
'$plunit_check'(_, true).

'$plunit_report'(_, _, passed) :- !.
'$plunit_report'(_, _, fixme(_)) :- !.
'$plunit_report'(Unit, Name, failed(Why)) :-
    format(user_error, "FAIL ~w:~w: ~q~n", [Unit, Name, Why]).

'$plunit_summary'(Failed) :-
    aggregate_all(count, '$plunit_result'(_, _, passed), Passed),
    aggregate_all(count, '$plunit_result'(_, _, failed(_)), Failed),
    aggregate_all(count, '$plunit_result'(_, _, blocked(_)), Blocked),
    aggregate_all(count, '$plunit_result'(_, _, fixme(_)), Fixme),
    format(user_error, "% ~w passed, ~w failed, ~w blocked, ~w fixme~n",
           [Passed, Failed, Blocked, Fixme]).

% SWI-Prolog's plunit settings: accepted, no effect here (tests always run
% when run_tests is called; .plt files are loaded by whoever runs them).
set_test_options(Options) :- must_be(list, Options).
load_test_files(_).
