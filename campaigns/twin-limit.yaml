# Twin limit family (issue 11 sec. 5, docs/twin.md "Shipped default model"): existing-wagon trios
# (Paper 3.2) in the corner of the paper's space where our MB's DF_EN is highest (the tightest
# curves, the faster target speeds: DF_EN falls with the radius, r = -0.78 in the training
# family), inside the twin's training ranges: the twin where it matters most. Not a training family.
#   rail-safety campaign run campaigns/twin-limit.yaml --workers 2 --out DIR
name: twin-limit
description: "Twin limit family: 40 existing-wagon trios, emergency braking in a 150-160 m curve at 32-40 km/h, LTD + MB"
samples: 40
seed: 1402
regime: P
stages: [ltd, mb]
wagons: existing
plcf_option: paper
traction_cut_rate: sampled
lcf_sources: false
space: {radius_max: 160, speed_min: 32}
