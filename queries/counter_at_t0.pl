% What was on the counter top at t0 (1700000000)?
findall(_N, (holds(on_Physical(X, knowrob:'CounterTop1'), 1700000000), rdf_global_id(knowrob:_N, X)), _L), sort(_L, OnCounter).
