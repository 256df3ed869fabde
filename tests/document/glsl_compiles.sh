#!/usr/bin/env bash
# Usage: glsl_compiles.sh PROBE_SH WORK_DIR
# Puts the `glsl` export of a small synthetic probe into a GLSL ES 3.00 fragment shader and
# compiles it with glslangValidator (Khronos reference front end). Exit 77 (skip) without it.
set -euo pipefail
probe_sh=$1 work=$2
if ! command -v glslangValidator >/dev/null; then
  echo "SKIP: glslangValidator not found (apt-get install glslang-tools)"
  exit 77
fi
mkdir -p "$work"
# A 4x2 equirect PFM: header, then little-endian float32 RGB, some texels 2.0, the rest 1.0.
{
  printf 'PF\n4 2\n-1.0\n'
  for i in $(seq 1 24); do
    if [ "$i" -le 6 ]; then printf '\x00\x00\x00\x40'; else printf '\x00\x00\x80\x3f'; fi
  done
} > "$work/glsl_probe.pfm"
{
  printf '#version 300 es\n'
  "$probe_sh" --format glsl "$work/glsl_probe.pfm"
  printf 'out highp vec4 color;\n'
  printf 'void main() { color = vec4(probeIrradiance(normalize(vec3(0.3, 0.5, 0.8))), 1.0); }\n'
} > "$work/glsl_probe.frag"
glslangValidator "$work/glsl_probe.frag"
echo "glslangValidator accepted the glsl export as a GLSL ES 3.00 fragment shader"
