# Slurm: `snakemake -s workflow/Snakefile --profile workflow/profiles/slurm` on a login node,
# from the repository root on the cluster's shared file system (built there, so the nodes run
# the same build/bin/bodyspace). Snakemake's own Slurm executor (7.19+) submits every job with
# sbatch and follows it with sacct; the `all` and `store` rules run on the login node. Set the
# partition and account of your cluster below. Each job registers its artifacts in a store of
# its own (WORK/stores/...), so no two nodes write one SQLite file over NFS; `store` imports
# them into WORK/store.
slurm: true
jobs: 100
latency-wait: 60          # s for a node's outputs to appear on the shared file system
rerun-incomplete: true    # a killed sweep resumes: the unfinished jobs run again
keep-going: true
printshellcmds: true
default-resources:
  - slurm_partition=compute
  - slurm_account=bodyspace
  - runtime=60            # minutes
  - mem_mb=4000
set-resources:
  - bench_shard:runtime=120
  - regress:runtime=120
  - train_body:mem_mb=8000
