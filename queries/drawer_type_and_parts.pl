% Is Drawer1 a container, what are its direct parts, and what are its joint limits?
rdfs_individual_of(knowrob:'Drawer1', knowrob:'Container'), map_direct_parts(knowrob:'Drawer1', _Parts0), findall(_N, (member(P, _Parts0), rdf_global_id(knowrob:_N, P)), Parts), object_joint(knowrob:'Drawer1', J, Type), joint_limits(J, Min, Max).
