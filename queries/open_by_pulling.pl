% Which containers open by pulling (prismatic joints)?
findall(_N, (opens_by_pulling(X), rdf_global_id(knowrob:_N, X)), _L), sort(_L, Containers).
