#!/bin/sh
# The instruction-set units of the lane simulator (src/analysis/lanes/lanes_avx*.cpp) are compiled
# with -mavx2 or -mavx512f. An inline function they define with vague linkage (nm: W, V) could
# be the copy the linker keeps for the whole program, and then run on a CPU without those
# instructions. So every such function they define must belong to their own renamed xsimd
# namespace (xsimd_avx2, xsimd_avx512: the flags -Dxsimd=...) or be the C++ runtime's
# personality reference. Weak objects (nm: V) are data, the same bytes whatever the instruction
# set (a constexpr table, the typeinfo the sanitizers emit), and are not counted.
# Usage: check_isa_symbols.sh OBJECT...
status=0
checked=0
for obj in "$@"; do
  case "$obj" in
    *lanes_avx2.cpp.o) ns=xsimd_avx2 ;;
    *lanes_avx512.cpp.o) ns=xsimd_avx512 ;;
    *) continue ;;
  esac
  checked=$((checked + 1))
  if ! symbols=$(nm -C --defined-only "$obj"); then  # a missing or unreadable object is a failure, not a pass
    echo "$obj: nm cannot read it"
    status=1
    continue
  fi
  bad=$(printf '%s\n' "$symbols" | awk '$2 == "W" || $2 == "u"' |
        grep -v "$ns" | grep -v 'DW.ref.__gxx_personality_v0')
  if [ -n "$bad" ]; then
    echo "$obj defines shared inline symbols outside $ns:"
    echo "$bad"
    status=1
  fi
done
if [ "$checked" -eq 0 ]; then
  echo "no instruction-set unit among the objects given"
  exit 1
fi
echo "checked $checked instruction-set units"
exit $status
