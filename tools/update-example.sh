#!/usr/bin/env bash
# Regenerates scenarios/example.toml from the schema (the fields() of each struct in
# include/blowout/params.hpp) and its defaults.
# A test fails when the file and the schema disagree.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/blowout}
{
  cat <<'HEAD'
# A scenario file showing every key, its unit, its allowed values and its meaning.
# Every key is optional: a key left out takes the paper configuration (docs/model.md),
# which is what the values below are. Units are SI; axes ISO 8855 (x forward, y left,
# z up; yaw and steer positive to the left); see docs/conventions.md.
#
#   blowout check scenarios/example.toml          validate
#   blowout run scenarios/example.toml --out out  run and write outputs
#   blowout run --set blowout.wheel=RL            override any key from the command line
#
# The steering may instead be a profile: [driver.steer] points = [[0.0, 0.0], [2.0, 0.01]]
# (t_s, delta_rad pairs, piecewise linear, held before the first and after the last).
# Regenerate this file with tools/update-example.sh.
HEAD
  "$exe" defaults | tail -n +2 |
    sed 's/^name = "paper-default".*/name = "example"  # short name of the scenario (default: the file name)/'
} >scenarios/example.toml
