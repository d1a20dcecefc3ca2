#!/bin/sh
# Runs a command, prints its output and exit code, and passes only when the code is the expected
# one and the output matches the expected (extended) regular expression.
expected=$1
regex=$2
shift 2
output=$("$@" 2>&1)
code=$?
printf '%s\n' "$output"
echo "exit=$code"
if [ "$code" -ne "$expected" ]; then
  echo "expected exit $expected, got $code"
  exit 1
fi
# As ctest matches: over the whole output at once (a '.' also crosses lines), exit line included.
if ! printf '%s\nexit=%s\n' "$output" "$code" | tr '\n' '\036' | grep -Eq -- "$regex"; then
  echo "the output does not match: $regex"
  exit 1
fi
