% SPDX-License-Identifier: BSD-3-Clause
%
% stream_property/2 over the query's streams (streams.cc keeps them).

% stream_property(?Stream, ?Property): Property holds for Stream: alias(A),
% file_name(F), mode(M), input, output, end_of_stream(E), type(T),
% encoding(E), eof_action(A), file_no(N), reposition(B). An alias given as
% Stream stands for its stream.
stream_property(S, P) :-
    (   nonvar(P), \+ '$stream_property_name'(P)
    ->  throw(error(domain_error(stream_property, P), context(stream_property/2, _)))
    ;   true
    ),
    (   nonvar(S)
    ->  '$stream_check'(S, H),
        '$stream_props'(H, Ps),
        member(P, Ps)
    ;   '$stream_handles'(Hs),
        member(S, Hs),
        '$stream_props'(S, Ps),
        member(P, Ps)
    ).

'$stream_property_name'(P) :-
    (   atom(P) -> memberchk(P, [input, output])
    ;   compound(P), functor(P, N, 1),
        memberchk(N, [alias, file_name, mode, end_of_stream, type, encoding, eof_action,
                      file_no, reposition, position, buffer, newline, bom, tty,
                      close_on_abort, representation_errors, timeout, nlink])
    ).
