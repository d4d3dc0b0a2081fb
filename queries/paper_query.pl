% Which container holds Cup67, and how is it opened? (the SOM+ paper's query, verbatim)
rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, knowrob:openingTrajectory, Traj), findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), Points).
