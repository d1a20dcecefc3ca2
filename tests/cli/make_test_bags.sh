#!/bin/sh
# Writes the bags the command-line tests read, into DIR: the default recording as a bag
# (cellplan-record --from), its first half (a bag cut off: no index), and random bytes named .bag.
set -e
record=$1
recording=$2
dir=$3
mkdir -p "$dir"
"$record" --from "$recording" --bag "$dir/paper_cell.bag"
size=$(wc -c < "$dir/paper_cell.bag")
head -c $((size / 2)) "$dir/paper_cell.bag" > "$dir/truncated.bag"
head -c 65536 /dev/urandom > "$dir/noise.bag"
