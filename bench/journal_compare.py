#!/usr/bin/env python3
"""Compare two runs of one study realization by realization (e.g. a rerun on a new binary against the
old results): each point's journal outputs, step counts and series lengths + checksums (the offsets in
series.bin differ with the finishing order). Usage: /usr/bin/python3 bench/journal_compare.py NEW_DIR OLD_DIR"""
import json, sys, statistics as st
def load(path):
    d = {}
    for l in open(path):
        r = json.loads(l)
        if 'i' in r and 'out' in r:
            d[r['i']] = r
    return d
import os
for point in sorted(p for p in os.listdir(sys.argv[1]) if p.startswith('point_')):
    a = load(f'{sys.argv[1]}/{point}/journal.jsonl'); b = load(f'{sys.argv[2]}/{point}/journal.jsonl')
    common = sorted(set(a) & set(b))
    same = sum(1 for i in common if a[i]['out'] == b[i]['out'] and [c[1:] for c in a[i]['series_at']] == [c[1:] for c in b[i]['series_at']]
               and dict(a[i]['diag'])['steps'] == dict(b[i]['diag'])['steps'])
    walls = [a[i]['wall_s'] for i in sorted(a)]
    steps = [dict(a[i]['diag'])['steps'] for i in sorted(a)]
    print(point, 'new', len(a), 'old', len(b), 'common', len(common), 'bitwise equal', same,
          'failed new', sum(1 for r in a.values() if not r.get('ok')))
    if walls:
        q = st.quantiles(walls, n=4) if len(walls) > 1 else [walls[0]] * 3
        print('  wall median %.1f s (quartiles %.1f-%.1f), steps mean %.0f (%d-%d), ms/step median %.3f' % (
            st.median(walls), q[0], q[2], st.mean(steps), min(steps), max(steps),
            st.median([w / s * 1e3 for w, s in zip(walls, steps)])))
