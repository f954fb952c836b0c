# Held-out test family of the default twin (issue 11 5): existing European wagon types
# (Paper 3.2 matching), a seed of its own, LTD + MB. The twin never sees it in training.
#   rail-safety campaign run campaigns/twin-holdout.yaml --out data/twin-holdout
#   rail-safety twin evaluate data/twin-holdout --json
name: twin-holdout
description: "Twin hold-out family: 100 existing-wagon trios (Paper 3.2), emergency braking in a 150-300 m curve, LTD + MB"
samples: 100
seed: 1401
regime: P
stages: [ltd, mb]
wagons: existing
plcf_option: paper
traction_cut_rate: sampled
lcf_sources: false
space: {}
