# shellcheck shell=bash
# Sourced by the bench scripts for their default output folder: a folder a run under
# bench/results/, named DATE_COMMIT[_KIND] (the UTC date and HEAD's short hash), as
# bench/results/README.md lists them.
#   results_folder [KIND]      bench/results/DATE_COMMIT[_KIND], relative to the repository
#   new_results_folder [KIND]  the same with _2, _3, ... added while that folder exists, so that
#                              a run never writes into an earlier one's
results_folder_repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
results_folder() {
  local rev
  rev=$(git -C "$results_folder_repo" rev-parse --short=7 HEAD 2>/dev/null || echo nogit)
  echo "bench/results/$(date -u +%F)_$rev${1:+_$1}"
}
new_results_folder() {
  local base dir n=2
  base=$(results_folder "$@")
  dir=$base
  while [ -e "$results_folder_repo/$dir" ]; do dir=${base}_$n; n=$((n + 1)); done
  echo "$dir"
}
