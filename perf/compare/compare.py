# SPDX-License-Identifier: Apache-2.0
# compare.py BASE_OUT NEW_OUT (two runs of perf/compare/outputs.sh): every output file byte for
# byte; stdout of each command (paired by order in the logs) byte for byte, except files/lines
# that carry wall-clock timings, which are compared with every number that follows "ms" / "_ms"
# keys masked.
import sys, os, re, hashlib
base, new = sys.argv[1], sys.argv[2]
def cmds(d):
    return [l[2:].rstrip('\n') for l in open(os.path.join(d, 'log')) if l.startswith('+ ')]
def outname(c):
    return hashlib.md5((c + '\n').encode()).hexdigest()[:8] + '.out'
TIMED = re.compile(r'(ms|_ms|latency|seconds|time|fps|per_s|throughput)', re.I)
def mask(text):
    # numbers in lines / JSON values that are timings
    text = re.sub(r'("[^"]*(?:ms|_ms|time|latency|seconds|fps|per_s)[^"]*"\s*:\s*)-?[0-9.eE+-]+', r'\1#', text)
    text = re.sub(r'[0-9]+(\.[0-9]+)?(e[-+]?[0-9]+)? ?ms\b', '#ms', text)
    return text
same = diff = masked = 0
report = []
cb, cn = cmds(base), cmds(new)
def norm(c, d): return c.split(' ', 1)[1].replace(d, 'D')
nb = {norm(c, base): outname(c) for c in cb}
nn = {norm(c, new): outname(c) for c in cn}
pairs = [(nb[k], nn[k], k) for k in nn if k in nb]
for k in nb:
    if k not in nn: report.append(f'not rerun: {k}')
files = []
for root, _, fs in os.walk(base):
    for f in fs:
        rel = os.path.relpath(os.path.join(root, f), base)
        if rel == 'log' or rel.endswith('.out'): continue
        files.append((rel, rel, rel))
for a, b, label in pairs + files:
    pa, pb = os.path.join(base, a), os.path.join(new, b)
    if not os.path.exists(pb):
        report.append(f'MISSING {label}'); diff += 1; continue
    x, y = open(pa, 'rb').read(), open(pb, 'rb').read()
    if x == y:
        same += 1; continue
    try:
        xs = mask(x.decode().replace(base, 'D')); ys = mask(y.decode().replace(new, 'D'))
    except UnicodeDecodeError:
        xs, ys = None, 1
    if xs == ys:
        masked += 1; report.append(f'same with timings masked: {label}')
    else:
        diff += 1; report.append(f'DIFFERENT {label}')
print('\n'.join(report))
print(f'{same} identical byte for byte, {masked} identical but for timings, {diff} different')
