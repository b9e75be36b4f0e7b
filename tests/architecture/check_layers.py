#!/usr/bin/env python3
"""The layers of docs/architecture.md, checked on every #include "..." of the source tree: a file may
include its own layer and the layers listed for it, nothing else. Exit 1 naming each offending line."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else '.')

# layer (path prefix) -> prefixes it may include, most specific layer first
ALLOWED = [
    ('dynamics/cloth/', ['dynamics/cloth/']),
    ('dynamics/hand/', ['dynamics/']),
    ('dynamics/muscles/', ['dynamics/']),
    ('dynamics/', ['dynamics/']),
    ('ocp/', ['ocp/']),
    ('solvers/', ['solvers/', 'ocp/']),
    ('problems/common/', ['problems/common/', 'dynamics/', 'ocp/', 'solvers/']),
    ('problems/walking/', ['problems/walking/', 'problems/common/', 'dynamics/', 'ocp/', 'solvers/']),
    ('problems/hand/', ['problems/hand/', 'problems/common/', 'dynamics/', 'ocp/', 'solvers/']),
    ('problems/cloth/', ['problems/cloth/', 'problems/common/', 'dynamics/', 'ocp/', 'solvers/']),
    ('problems/tasks', ['problems/', 'dynamics/', 'ocp/', 'solvers/']),
    ('problems/cli/', ['problems/', 'dynamics/', 'ocp/', 'solvers/']),
]
# the rigid-body core knows none of its subfolders
CORE_FORBIDDEN = ['dynamics/hand/', 'dynamics/muscles/', 'dynamics/cloth/']

include = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
bad = []
checked = 0
for path in sorted(root.glob('**/*.[ch]pp')):
    rel = path.relative_to(root).as_posix()
    layer = next(((p, a) for p, a in ALLOWED if rel.startswith(p)), None)
    if layer is None or rel.startswith(('build/', 'tests/', 'benchmarks/')):
        continue
    prefix, allowed = layer
    for n, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1):
        m = include.match(line)
        if not m:
            continue
        checked += 1
        target = m.group(1)
        ok = any(target.startswith(a) for a in allowed)
        if prefix == 'dynamics/' and any(target.startswith(f) for f in CORE_FORBIDDEN):
            ok = False
        if prefix != 'problems/cli/' and target.startswith('problems/cli/'):
            ok = False
        if not ok:
            bad.append(f'{rel}:{n}: {prefix} may not include "{target}" (docs/architecture.md)')
print('\n'.join(bad) if bad else f'layers: {checked} includes, each within its layer')
sys.exit(1 if bad else 0)
