#!/bin/sh
# Runs a command, prints its output and exit code, and passes when the code is the expected one.
expected=$1
shift
"$@" 2>&1
code=$?
echo "exit=$code"
[ "$code" -eq "$expected" ]
