#!/usr/bin/env bash
# The CLI on an emulated CPU of one instruction-set level (qemu-user never executes an instruction the
# model lacks: an AVX-512 instruction reached on an AVX2 model is SIGILL). For each scene:
#   - the dispatcher picks the model's level (--stats json's "isa");
#   - with exact reciprocals (--rsqrt exact) the image equals, bit for bit, the native run with
#     TESSERA_ISA forced to that level;
#   - with the default math it is within one 8-bit unit of it everywhere (the hardware's rcp/rsqrt
#     estimates are approximations that differ between CPUs, qemu's included).
# usage: emulated_cpu.sh QEMU CPU_MODEL ISA TESSERA_CLI WORK_DIR [SCENE...]   (no scene: the built-in one)
set -euo pipefail
qemu=$1 model=$2 isa=$3 cli=$4 work=$5
shift 5
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=("")
mkdir -p "$work"
size=(--width 160 --height 90)
failures=0
for scene in "${scenes[@]}"; do
  name=$(basename "${scene:-built-in}")
  input=()
  [ -n "$scene" ] && input=("$scene")
  for math in default exact; do
    extra=()
    [ "$math" = exact ] && extra=(--rsqrt exact)
    native="$work/$name.$math.native.png" emulated="$work/$name.$math.$model.png"
    TESSERA_ISA=$isa "$cli" render "${input[@]}" -o "$native" "${size[@]}" "${extra[@]}" >/dev/null
    stats=$("$qemu" -cpu "$model" "$cli" render "${input[@]}" -o "$emulated" "${size[@]}" "${extra[@]}" --stats json 2>/dev/null) || {
      echo "FAIL $name ($math math): tessera exited with $? under qemu -cpu $model"; failures=$((failures + 1)); continue; }
    picked=$(sed -n 's/^ *"isa": "\(.*\)",\{0,1\}$/\1/p' <<<"$stats")
    if [ "$picked" != "$isa" ]; then
      echo "FAIL $name: under -cpu $model the dispatcher picked '$picked', not $isa"; failures=$((failures + 1)); continue
    fi
    if [ "$math" = exact ]; then
      cmp -s "$native" "$emulated" || { echo "FAIL $name (exact math): image differs from the native $isa run"; failures=$((failures + 1)); continue; }
    else
      idiff -warn 0.004 -fail 0.004 "$native" "$emulated" >/dev/null || {
        echo "FAIL $name (default math): more than one unit from the native $isa run"; failures=$((failures + 1)); continue; }
    fi
    echo "ok   $name ($math math) on -cpu $model: $isa, same image as native"
  done
done
[ "$failures" -eq 0 ]
