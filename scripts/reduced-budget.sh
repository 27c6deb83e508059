# The reduced budget of docs/results.md's findings (method §9 at about 1/20 of its planning and
# 1/100 of its learning budget), sourced by scripts/results.sh and `scripts/thesis.sh reduced`
# so both plan at the same budget.
# shellcheck disable=SC2034  # used by the scripts that source this file
reduced_plans=(--runs 3 --primitive-seconds 5 --plan-iterations 60 --max-expansions 3)
reduced_learning=(--learn-iterations 5 --particles 8 --rounds 2)
