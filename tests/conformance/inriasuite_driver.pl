% SPDX-License-Identifier: MIT
% Checks one vector of the INRIA ISO conformance suite: '$conf_vector'(+Text,
% -Result) reads Text ("[Goal, Expected]") with the suite's operator, runs Goal
% and compares the outcome with Expected. Result is pass, skip(Why) or
% fail(What) with What one of failed, succeeded, raised(Ball), wrong(Got) and
% syntax(Error). Substitution lists compare every named variable of the goal
% (those not listed must stay distinct unbound variables) as variants.
:- op(20, xfx, <--).
:- dynamic(bar/1).
:- dynamic(foo/1).

% The original driver's helpers that some vectors call.
run_tests(_).

exists(Name/Arity) :-
    functor(Head, Name, Arity),
    catch(predicate_property(Head, _), _, fail),
    !.

'$conf_vector'(Text, Result) :-
    (   catch(atom_to_term(Text, Term, Bindings), Error, true)
    ->  (   nonvar(Error)
        ->  Result = fail(syntax(Error))
        ;   Term = [Goal, Expected]
        ->  '$conf_run'(Goal, Expected, Bindings, Result)
        ;   Result = skip(form(Term))
        )
    ;   Result = fail(syntax(no_term))
    ).

'$conf_run'(_, impl_defined, _, skip(impl_defined)) :-
    !.
'$conf_run'(_, system_error, _, skip(system_error)) :-
    !.
'$conf_run'(Goal, success, _, Result) :-
    !,
    (   catch(Goal, Ball, true)
    ->  (   var(Ball)
        ->  Result = pass
        ;   Result = fail(raised(Ball))
        )
    ;   Result = fail(failed)
    ).
'$conf_run'(Goal, failure, _, Result) :-
    !,
    (   catch(Goal, Ball, true)
    ->  (   var(Ball)
        ->  Result = fail(succeeded)
        ;   Result = fail(raised(Ball))
        )
    ;   Result = pass
    ).
'$conf_run'(Goal, Expected, Bindings, Result) :-
    '$conf_is_list'(Expected),
    !,
    term_variables(Goal, GoalVars),
    '$conf_named_vars'(Bindings, GoalVars, Names, Template),
    findall(S,
            ( catch(Goal, Ball, true),
              (   var(Ball)
              ->  S = sol(Template)
              ;   S = ball(Ball)
              )
            ),
            Sols),
    (   memberchk(ball(B), Sols)
    ->  Result = fail(raised(B))
    ;   '$conf_expected'(Expected, Template, Exps),
        '$conf_sols'(Sols, Got),
        (   '$conf_same_solutions'(Got, Exps)
        ->  Result = pass
        ;   '$conf_show'(Got, Names, Shown),
            Result = fail(wrong(Shown))
        )
    ).
'$conf_run'(Goal, Expected, _, Result) :-
    (   catch(Goal, Ball, true)
    ->  (   var(Ball)
        ->  Result = fail(succeeded)
        ;   Ball = error(Formal, _),
            \+ \+ Formal = Expected
        ->  Result = pass
        ;   Result = fail(raised(Ball))
        )
    ;   Result = fail(failed)
    ).

'$conf_is_list'(X) :-
    (   X == []
    ->  true
    ;   nonvar(X),
        X = [_|T],
        '$conf_is_list'(T)
    ).

% The named variables of the goal (in Bindings order) and their names.
'$conf_named_vars'([], _, [], []).
'$conf_named_vars'([N=V|Bs], GoalVars, Ns, Vs) :-
    (   var(V),
        '$conf_var_in'(GoalVars, V)
    ->  Ns = [N|Ns1],
        Vs = [V|Vs1]
    ;   Ns = Ns1,
        Vs = Vs1
    ),
    '$conf_named_vars'(Bs, GoalVars, Ns1, Vs1).

'$conf_var_in'([X|Xs], V) :-
    (   X == V
    ->  true
    ;   '$conf_var_in'(Xs, V)
    ).

'$conf_sols'([], []).
'$conf_sols'([sol(T)|Ss], [T|Ts]) :-
    '$conf_sols'(Ss, Ts).

% The expected value of Template for each substitution list.
'$conf_expected'([], _, []).
'$conf_expected'([Sub|Subs], Template, [Exp|Exps]) :-
    copy_term(Template-Sub, Exp-SubCopy),
    '$conf_apply'(SubCopy),
    '$conf_expected'(Subs, Template, Exps).

'$conf_apply'([]).
'$conf_apply'([V <-- Value|Subs]) :-
    V = Value,
    '$conf_apply'(Subs).

'$conf_same_solutions'([], []).
'$conf_same_solutions'([G|Gs], [E|Es]) :-
    '$conf_variant'(G, E),
    '$conf_same_solutions'(Gs, Es).

'$conf_variant'(A, B) :-
    '$conf_subsumes'(A, B),
    '$conf_subsumes'(B, A).

% With the occurs check: a wrong answer may share a variable with a term
% that contains it (B = X against B <-- call(X)).
'$conf_subsumes'(General, Specific) :-
    \+ \+ ( term_variables(Specific, SV0),
            unify_with_occurs_check(General, Specific),
            term_variables(SV0, SV1),
            SV1 == SV0
          ).

% The solutions as Name <-- Value lists, for the failure report.
'$conf_show'([], _, []).
'$conf_show'([T|Ts], Names, [Sub|Subs]) :-
    '$conf_pair'(Names, T, Sub),
    '$conf_show'(Ts, Names, Subs).

'$conf_pair'([], [], []).
'$conf_pair'([N|Ns], [V|Vs], [N <-- V|Ps]) :-
    '$conf_pair'(Ns, Vs, Ps).
