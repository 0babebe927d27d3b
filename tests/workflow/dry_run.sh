#!/usr/bin/env bash
# The sweep (workflow/Snakefile) planned without running anything (`snakemake -n`): locally as
# `make sweep` runs it, and under the Slurm and Kubernetes profiles (there is no cluster here).
# Each plan must hold every job of the config: 2 arms' babbling and training, a pipeline per
# layout, the bench's shards and their merge, the regression and the store's import.
# Usage: tests/workflow/dry_run.sh SOURCE_DIR
set -euo pipefail
src="$(cd "${1:?usage: dry_run.sh SOURCE_DIR}" && pwd)"
py=/usr/bin/python3  # Debian's, where the snakemake package is
"$py" -c 'import snakemake' 2>/dev/null || {
  echo "dry_run: Debian's snakemake is not installed (make deps installs it)" >&2
  exit 1
}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Job counts of a dry run's "Job stats" table: "rule count".
counts() { awk '/^Job stats:/{on=1; next} on && /^total/{exit} on && NF>=2 && $2 ~ /^[0-9]+$/ {print $1, $2}'; }

expect() {  # expect NAME OUTPUT_FILE
  local name="$1" out="$2" want
  want=$'babble 2\nbabble_body 2\nbench_merge 1\nbench_shard 10\ncalibrate 2\nperceive 10\nplan 10\nregress 1\nrender 10\nscene 10\nsim 10\nstore 1\ntrain_body 2\ntrain_correction 2\ntrain_space 2'
  local got
  got="$(counts < "$out" | grep -v '^all ' | sort)"
  if [[ "$got" != "$want" ]]; then
    echo "dry_run: $name: unexpected jobs:" >&2
    diff <(echo "$want") <(echo "$got") >&2 || true
    tail -20 "$out" >&2
    exit 1
  fi
  echo "dry_run: $name: $(counts < "$out" | awk '{n+=$2} END{print n}') jobs planned"
}

run() {  # run NAME OUTPUT_FILE SNAKEMAKE_ARGS...
  local name="$1" out="$2"
  shift 2
  if ! (cd "$tmp/$name" && "$@" > "$out" 2>&1); then
    echo "dry_run: $name: snakemake failed:" >&2
    tail -30 "$out" >&2
    exit 1
  fi
}

for name in local slurm kubernetes; do mkdir -p "$tmp/$name"; done
common=(-s "$src/workflow/Snakefile" -n --config work=sweep_out)
run local "$tmp/local.out" "$py" -m snakemake "${common[@]}" --cores 2
expect local "$tmp/local.out"
# Two cores: no job asks for more than it gets.
grep -q "threads: 2" "$tmp/local.out"

run slurm "$tmp/slurm.out" "$py" -m snakemake "${common[@]}" --profile "$src/workflow/profiles/slurm"
expect slurm "$tmp/slurm.out"

run kubernetes "$tmp/kubernetes.out" "$py" "$src/tests/workflow/offline_remote.py" "${common[@]}" \
  --profile "$src/workflow/profiles/kubernetes"
expect kubernetes "$tmp/kubernetes.out"
# Without a shared file system every job's files go through the bucket.
grep -q "bodyspace-sweeps/sweep_out/bench/merged" "$tmp/kubernetes.out" || {
  echo "dry_run: kubernetes: outputs are not in the bucket" >&2
  exit 1
}

# The config drives the plan: 4 shards are 4 bench jobs (and the counts above can differ).
run local "$tmp/four.out" "$py" -m snakemake "${common[@]}" --cores 2 \
  --config 'bench={shards: 4, scenes: detected, exact: false, extra: []}'
counts < "$tmp/four.out" | grep -qx 'bench_shard 4' || {
  echo "dry_run: a 4-shard config did not plan 4 shards" >&2
  exit 1
}
echo "dry_run: ok"
