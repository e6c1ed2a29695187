#!/usr/bin/env bash
# The layer exports only GL, GLX, EGL and OSMesa names, dlsym and dlclose,
# and the exec/spawn calls that take an environment (--follow-children),
# every registry command among them, and needs no C++ runtime from the program.
set -euo pipefail
lib=$1
inc=$2
names=$(nm -D --defined-only "$lib" | awk '{print $3}')
bad=$(grep -vE '^(gl|egl|OSMesa)[A-Za-z0-9_]*$|^(dlsym|dlclose|execve|execvpe|execle|fexecve|posix_spawn|posix_spawnp)$' <<<"$names" || true)
if [[ -n "$bad" ]]; then echo "unexpected exports:"; echo "$bad" | head -20; exit 1; fi
want=$(grep -oE '^RESTYLE_(FORWARD|ALIAS)\([^,]*, [A-Za-z0-9_]+' "$inc" | awk '{print $NF}' | sort)
missing=$(comm -23 <(echo "$want") <(sort <<<"$names"))
if [[ -n "$missing" ]]; then echo "registry commands not exported:"; echo "$missing" | head -20; exit 1; fi
if readelf -d "$lib" | grep -E 'NEEDED.*(libstdc\+\+|libgcc_s)'; then echo "the C++ runtime must be linked statically"; exit 1; fi
for hook in glBegin glXSwapBuffers glXGetProcAddressARB eglGetProcAddress eglSwapBuffers eglMakeCurrent \
            OSMesaMakeCurrent OSMesaGetProcAddress dlsym dlclose execve posix_spawn; do
  grep -qx "$hook" <<<"$names" || { echo "missing hook $hook"; exit 1; }
done
echo "exports ok: $(wc -l <<<"$names") names, $(wc -l <<<"$want") registry commands"
