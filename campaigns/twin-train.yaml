# The training family of the default twin (issue 11 3, Paper 3.2: "trained with 400
# samples" of randomly generated wagons): the paper's input space, a seed of its own so the
# paper family (campaigns/paper.yaml, seed 2026) stays unseen by the twin, LTD + MB stages.
# The dataset grows in steps (the runner resumes); rail_twin/data/models/default/ is fitted
# on it and holds its provenance (git commit of the MB physics, spec fingerprint).
#   rail-safety campaign run campaigns/twin-train.yaml --out data/twin-train
name: twin-train
description: "Twin training family: 400 random wagon trios (Paper 3.2), emergency braking in a 150-300 m curve, LTD + MB"
samples: 400
seed: 1400
regime: P
stages: [ltd, mb]
wagons: random
plcf_option: paper
traction_cut_rate: sampled
lcf_sources: false
space: {}
