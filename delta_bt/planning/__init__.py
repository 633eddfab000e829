"""Task planning: PDDL domain and problems, plan translation, grounded plan search, planner backends.

Never imports py_trees.
"""
