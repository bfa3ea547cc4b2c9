#!/usr/bin/env python3
"""scripts/check_layering.py LAYERS_FILE SOURCE_DIR — fails (exit 1) on an
#include that goes against the libraries' direction.

LAYERS_FILE (written by CMake, radiosity/CMakeLists.txt) has one line per
radiosity library, "name:dep1;dep2", listing the libraries it may use
directly; what they use it may use too. Rules checked on every .h/.cpp:
  - beams/ includes only beams/ (geometry knows nothing of light);
  - radiosity/<lib>/ includes only its own library, the libraries below it,
    and beams/; a header from io/mgf/ belongs to io;
  - nothing includes a radiosity header as "radiosity/...", and the libraries
    include nothing by a relative "../" path (the check could not see it);
  - apps/, tests/, bench/, fuzz/ may include any library.
"""
import os, re, sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)

def main():
  layers_file, root = sys.argv[1], sys.argv[2]
  uses = {}
  for line in open(layers_file):
    line = line.strip()
    if not line:
      continue
    name, _, deps = line.partition(':')
    uses[name] = [d for d in deps.split(';') if d]
  def closure(lib, seen=None):
    seen = set() if seen is None else seen
    for d in uses.get(lib, []):
      if d not in seen:
        seen.add(d)
        closure(d, seen)
    return seen
  allowed = {lib: closure(lib) | {lib} for lib in uses}
  radiosity = os.path.join(root, 'radiosity')
  errors = []
  def lib_of_include(path):
    head = path.split('/')[0]
    return head if head in uses else None
  for top in ('beams', 'radiosity', 'apps', 'tests', 'bench', 'fuzz'):
    for dirpath, _, files in os.walk(os.path.join(root, top)):
      for f in files:
        if not f.endswith(('.h', '.cpp')):
          continue
        path = os.path.join(dirpath, f)
        rel = os.path.relpath(path, root)
        parts = rel.split(os.sep)
        if top == 'radiosity':
          if len(parts) < 3:
            errors.append(f'{rel}: radiosity sources live in a library folder (radiosity/<lib>/)')
            continue
          mine = parts[1]
          if mine not in uses:
            errors.append(f'{rel}: folder radiosity/{mine} is not a library in radiosity/CMakeLists.txt')
            continue
        text = open(path, encoding='utf-8', errors='replace').read()
        for m in INCLUDE.finditer(text):
          inc = m.group(1)
          line = text.count('\n', 0, m.start()) + 1
          where = f'{rel}:{line}: #include "{inc}"'
          if inc.startswith('radiosity/') or (inc.startswith('../') and top in ('beams', 'radiosity')):
            errors.append(f'{where}: name a library header as "<lib>/<file>.h"')
            continue
          target = lib_of_include(inc)
          if top == 'beams':
            if target is not None:
              errors.append(f'{where}: beams/ is geometry and must not include radiosity/{target}')
          elif top == 'radiosity' and target is not None and target not in allowed[mine]:
            errors.append(f'{where}: radiosity/{mine} may not use {target} '
                          f'(it may use: {", ".join(sorted(allowed[mine] - {mine})) or "nothing"})')
  if errors:
    print('layering check failed (docs/ARCHITECTURE.md, "Libraries"):', file=sys.stderr)
    for e in errors:
      print('  ' + e, file=sys.stderr)
    sys.exit(1)

main()
