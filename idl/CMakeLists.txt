# dfc_idl: the DDS topic types (dfc_policy, dfc_transitions, dfc_sample_*, dfc_status, dfc_control),
# generated with idlc_generate. Only common/dds may link it. The types arrive with the distributed
# actor-learner issue; until then this folder declares nothing.
