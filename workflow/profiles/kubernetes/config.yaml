# Kubernetes: `snakemake -s workflow/Snakefile --profile workflow/profiles/kubernetes` from the
# repository root, with kubectl configured for the cluster and S3 credentials in the
# environment (AWS_ACCESS_KEY_ID, AWS_SECRET_ACCESS_KEY). Snakemake's Kubernetes executor runs
# every job in a pod of `container-image` and, with no shared file system, moves inputs and
# outputs through the bucket below (default-remote-prefix); `all` and `store` run here. The
# image needs the build at the path `bodyspace` names (set below), the regression baselines at
# `baselines`, and Snakemake itself (Debian 12 with snakemake, the project's
# debian-packages.txt and a build of this commit will do). Each job writes its artifacts into a
# store of its own, an output like any other; `store` imports them all into WORK/store here.
kubernetes: bodyspace                 # namespace
container-image: registry.example.org/bodyspace:latest
default-remote-provider: S3
default-remote-prefix: bodyspace-sweeps
jobs: 50
rerun-incomplete: true
keep-going: true
printshellcmds: true
default-resources:
  - mem_mb=4000
  - disk_mb=20000
config:
  - bodyspace=/opt/bodyspace/build/bin/bodyspace
  - baselines=/opt/bodyspace/tests/regress
