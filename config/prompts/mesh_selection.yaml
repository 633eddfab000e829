# Prompt for mapping an action parameter to a mesh-database entry (the paper's Fig. 5b), for an
# optional LLM mesh selector. The offline default matches names by token similarity instead.
system: You match object descriptions to entries of a mesh database.
task: |-
  Mesh database entries: {meshes}
  Which entry is "{parameter}"? Answer with the entry name only.
