"""The offline language front end: instruction text -> requests with the scene's names.

``normalise`` (lower case, multi-word expressions, filler) -> ``lexicon`` (word classes) ->
``syntax`` (the LALR grammar ``grammar.lark``, parsed by lark, into clauses) -> ``semantics``
(each clause's frame, with ``resolve`` matching its phrases to the scene's objects and
locations). The rules backend (:mod:`delta_bt.planning.backends.rules`) turns the requests into
a skeleton and a goal.
"""
