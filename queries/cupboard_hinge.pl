% What is Door1 hinged to, and how far does it open?
rdf_has(knowrob:'Door1', knowrob:hingedTo, _Body0), rdf_global_id(knowrob:Body, _Body0), object_joint(knowrob:'Door1', J, Type), joint_limits(J, Min, Max).
