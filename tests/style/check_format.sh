#!/usr/bin/env bash
# The house style (.clang-format at the repository root) holds for every C++ file under
# src/, include/ and tests/. Skipped (exit 77) without clang-format 14, Debian 12's: other
# versions lay out some constructs differently, so their verdict would not be this one.
#   tests/style/check_format.sh SOURCE_DIR
set -uo pipefail
root=${1:?usage: check_format.sh SOURCE_DIR}
tool=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$tool" ]; then echo "skipped: clang-format 14 is not installed (apt install clang-format)"; exit 77; fi
version=$("$tool" --version | sed -n 's/.*version \([0-9]*\)\..*/\1/p')
if [ "$version" != 14 ]; then echo "skipped: $tool is version $version, the house style is clang-format 14's"; exit 77; fi
cd "$root" || exit 2
mapfile -t files < <(find src include tests -name '*.cpp' -o -name '*.hpp' | sort)
if [ "${#files[@]}" -eq 0 ]; then echo "no C++ files under $root/{src,include,tests}"; exit 1; fi
# One clang-format for every file (it names each offending line on stderr). Its own failure
# (a bad .clang-format, a crash) is a failure here, not a pass with nothing parsed.
report=$(mktemp)
trap 'rm -f "$report"' EXIT
"$tool" --style=file --dry-run -Werror "${files[@]}" > "$report" 2>&1
status=$?
mapfile -t bad < <(sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error:.*/\1/p' "$report" | sort -u)
for f in "${bad[@]}"; do echo "not in the house style: $f   (fix: clang-format -i $f)"; done
if [ "$status" -ne 0 ] && [ "${#bad[@]}" -eq 0 ]; then
  echo "clang-format failed (exit $status):"; head -20 "$report"; exit 1
fi
echo "${#files[@]} files checked, ${#bad[@]} not in the house style"
[ "${#bad[@]}" -eq 0 ]
