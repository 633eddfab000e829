# Liquid colours and how they mix (used by the simulator's pour rule and the chemical-lab task).
# rgb: display colour in [0, 1]. mixes: the colour a mixture shows, keyed by the set of base
# colours present at >= min_fraction of its volume (order does not matter).
min_fraction: 0.15
colors:
  blue: [0.10, 0.25, 0.90]
  yellow: [0.95, 0.85, 0.10]
  red: [0.85, 0.10, 0.10]
  green: [0.15, 0.70, 0.20]
  purple: [0.50, 0.15, 0.65]
  orange: [0.95, 0.50, 0.05]
  brown: [0.40, 0.25, 0.10]
  clear: [0.85, 0.90, 0.95]
mixes:
  - {of: [blue, yellow], gives: green}
  - {of: [red, blue], gives: purple}
  - {of: [red, yellow], gives: orange}
  - {of: [red, yellow, blue], gives: brown}
  - {of: [blue, clear], gives: blue}
  - {of: [yellow, clear], gives: yellow}
  - {of: [red, clear], gives: red}
unlisted_mix: brown   # the colour of any mixture the table does not list
