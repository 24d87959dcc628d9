#!/usr/bin/env bash
# bench/stack_usage.sh — the deepest stack LandingController<double>'s public calls can need, as
# g++ -O2 compiles them (a static upper bound from GCC's call graph, bench/stack_usage.py).
#
#   bench/stack_usage.sh [compiler]      default g++ (GCC 10 or newer: -fcallgraph-info)
#
# Prints each entry point twice: with every path, then without the deck acceleration predictor
# (LandingParams::deck_accel_prediction, off by default), and the path that sets each bound.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "${here}/.." && pwd)"
cxx="${1:-g++}"
work="$(mktemp -d)"
trap 'rm -rf "${work}"' EXIT
cat > "${work}/stack.cpp" <<'CPP'
#include "deckland/deckland.hpp"
template class deckland::LandingController<double>;
CPP
(cd "${work}" && "${cxx}" -std=c++17 -O2 -DNDEBUG -fcallgraph-info=su -I "${root}/include" \
  -I /usr/include/eigen3 -c stack.cpp -o stack.o)
echo "== every path (${cxx} -O2)"
python3 "${here}/stack_usage.py" "${work}/stack.ci"
echo "== without DeckAccelPredictor (deck_accel_prediction off, the default)"
python3 "${here}/stack_usage.py" "${work}/stack.ci" --exclude DeckAccelPredictor
