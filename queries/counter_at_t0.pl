% What was on the counter top at t0 (1700000000)?
findall(N, (holds(on_Physical(X, knowrob:'CounterTop1'), 1700000000), rdf_global_id(knowrob:N, X)), L), sort(L, OnCounter).
