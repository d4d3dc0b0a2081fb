% Which containers open by pulling (prismatic joints)?
findall(N, (opens_by_pulling(X), rdf_global_id(knowrob:N, X)), L), sort(L, Containers).
