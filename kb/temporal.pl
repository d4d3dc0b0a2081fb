% SPDX-License-Identifier: BSD-3-Clause
%
% KnowRob's temporal relations (its comp_temporal names and answers). An
% event has knowrob:startTime and knowrob:endTime, TimePoint individuals
% named ...#timepoint_<seconds>; an event without an endTime ends when it
% starts. The interval relations are Allen's, on those numbers.

%% time_point_value(+TimePoint, -Seconds) is semidet.
time_point_value(TimePoint, Seconds) :-
    atom(TimePoint),
    rdf_split_url(_, Local, TimePoint),
    atom_concat('timepoint_', Digits, Local),
    catch(atom_number(Digits, Seconds), error(syntax_error(_), _), fail).

%% start_time_value(+Event, -Seconds) is nondet.
start_time_value(Event, Seconds) :-
    rdf_has(Event, 'http://knowrob.org/kb/knowrob.owl#startTime', TimePoint),
    time_point_value(TimePoint, Seconds).

%% end_time_value(+Event, -Seconds) is nondet.
end_time_value(Event, Seconds) :-
    (   rdf_has(Event, 'http://knowrob.org/kb/knowrob.owl#endTime', TimePoint),
        time_point_value(TimePoint, Seconds)
    ->  true
    ;   start_time_value(Event, Seconds)
    ).

% Both ends of an interval, the end read as end_time_value/2 does.
'$somkb_interval'(Event, Start, End) :-
    start_time_value(Event, Start),
    end_time_value(Event, End).

%% comp_temporallySubsumes(?Long, ?Short): Short lies within Long (both with
%% an explicit start and end).
comp_temporallySubsumes(Long, Short) :-
    '$somkb_explicit_interval'(Long, LS, LE),
    '$somkb_explicit_interval'(Short, SS, SE),
    SS =< SE, LS =< SS, SS =< LE, LS =< SE, SE =< LE.
'$somkb_explicit_interval'(Event, Start, End) :-
    rdf_triple('http://knowrob.org/kb/knowrob.owl#startTime', Event, S),
    rdf_triple('http://knowrob.org/kb/knowrob.owl#endTime', Event, E),
    time_point_value(S, Start),
    time_point_value(E, End).

%% comp_after(?Earlier, ?Later): two TimePoints, Earlier before Later.
comp_after(Earlier, Later) :-
    rdf_has(Earlier, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type',
            'http://knowrob.org/kb/knowrob.owl#TimePoint'),
    rdf_has(Later, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type',
            'http://knowrob.org/kb/knowrob.owl#TimePoint'),
    time_point_value(Earlier, T1),
    time_point_value(Later, T2),
    T1 < T2.

%% comp_duration(?Event, ?Seconds): endTime minus startTime.
comp_duration(Event, Seconds) :-
    rdf_has(Event, 'http://knowrob.org/kb/knowrob.owl#startTime', S),
    rdf_has(Event, 'http://knowrob.org/kb/knowrob.owl#endTime', E),
    time_point_value(S, Start),
    time_point_value(E, End),
    Seconds is End - Start.

comp_equalI(I1, I2) :-
    '$somkb_interval'(I1, S, E), '$somkb_interval'(I2, S, E).
comp_beforeI(I1, I2) :-
    end_time_value(I1, E1), start_time_value(I2, S2), E1 < S2.
comp_afterI(I1, I2) :- comp_beforeI(I2, I1).
comp_overlapsI(I1, I2) :-
    '$somkb_interval'(I1, S1, E1), '$somkb_interval'(I2, S2, E2),
    S1 < S2, E1 > S2, E1 < E2.
comp_overlapsInvI(I1, I2) :- comp_overlapsI(I2, I1).
comp_meetsI(I1, I2) :-
    end_time_value(I1, T), start_time_value(I2, T).
comp_meetsInvI(I1, I2) :- comp_meetsI(I2, I1).
comp_duringI(I1, I2) :-
    '$somkb_interval'(I1, S1, E1), '$somkb_interval'(I2, S2, E2),
    S1 > S2, E1 < E2.
comp_duringInvI(I1, I2) :- comp_duringI(I2, I1).
comp_startsI(I1, I2) :-
    '$somkb_interval'(I1, S1, E1), '$somkb_interval'(I2, S2, E2),
    S1 =:= S2, E1 < E2.
comp_startsInvI(I1, I2) :- comp_startsI(I2, I1).
comp_finishesI(I1, I2) :-
    '$somkb_interval'(I1, S1, E1), '$somkb_interval'(I2, S2, E2),
    S1 > S2, E1 =:= E2.
comp_finishesInvI(I1, I2) :- comp_finishesI(I2, I1).
