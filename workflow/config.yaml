# Parameters of the sweep (workflow/Snakefile). Override top-level ones on the command line
# (make sweep SWEEP_ARGS="--config work=other_out"), nested ones with a file of your own
# (SWEEP_ARGS="--configfile my.yaml", only the keys that change): `--config budgets={...}`
# would make every value a string, which Snakemake sees as changed parameters.
# Paths are relative to the directory snakemake runs in (the repository root for `make sweep`).

bodyspace: build/bin/bodyspace  # the stages' front; on a cluster, where the nodes find it
work: sweep_out                 # everything the sweep writes; the merged store is work/store
cell: ""                        # cell file; empty: the built-in reference cell

# Arms of the cell to babble and train (every arm the planner needs).
arms: [rx130b, tx90l]

# Layout kinds of the per-layout pipeline (render, perceive, plan, sim) and of the bench.
kinds: [structured, scattered, redundant, cooperation, two-types]

seeds:
  babble: 101       # the space map's babbling (and the calibration's)
  body_babble: 102  # the body model's own smaller log
  train: 101        # training: data split, initial weights, neurons
  layouts: [1, 2]   # per-layout pipeline: one layout per kind and seed
  bench: 50         # bench: seeds per kind (5 kinds x 50 = 250 layouts)
  bench_first: 1

# What the models learn from and how large they are.
models:
  space_samples: 4000
  body_samples: 1000
  hidden: [32, 41]
  correction_hidden: [16, 16]

# What the jobs may spend. Training has no time budget by default: with one, the model would
# depend on the machine's speed, and jobs on a cluster run on different machines.
budgets:
  body_epochs: 25
  correction_epochs: 40
  restarts: 1
  train_threads: 2      # threads per training job; fixed, so a model is the same on any node
  body_time_budget: 0   # s; 0: none
  frames: 5             # depth frames rendered and fused per layout
  exact_time_limit: 10  # s of the exact reference's search per layout (with bench.exact)

bench:
  shards: 10
  scenes: detected      # detected or true
  exact: false          # also the exact reference (slow: up to exact_time_limit per layout)
  extra: []             # further `bench plan` flags, e.g. ["--no-field"]

regress: quick          # the pinned pipeline against BASELINES/<profile>.json; none: skip
baselines: ""           # directory of the regression baselines; empty: the repository's tests/regress
