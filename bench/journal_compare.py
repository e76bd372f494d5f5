#!/usr/bin/env python3
"""Compare two runs of one study realization by realization (e.g. a rerun on a new binary against the
old results): each point's journal outputs, step counts and series lengths + checksums (the offsets in
series.bin differ with the finishing order, so they are not compared). Also prints the new run's wall
time per realization and per step. Exit status 1 if any realization both runs hold differs.
Usage: /usr/bin/python3 bench/journal_compare.py NEW_DIR OLD_DIR"""
import json
import os
import statistics as st
import sys


def load(path):
    runs = {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if 'i' in r and 'out' in r:
                runs[r['i']] = r
    return runs


def fingerprint(r):
    return (r['out'], [c[1:] for c in r.get('series_at', [])], dict(r.get('diag', [])).get('steps'))


differ = 0
for point in sorted(p for p in os.listdir(sys.argv[1]) if p.startswith('point_')):
    a = load(f'{sys.argv[1]}/{point}/journal.jsonl')
    b = load(f'{sys.argv[2]}/{point}/journal.jsonl')
    common = sorted(set(a) & set(b))
    unequal = [i for i in common if fingerprint(a[i]) != fingerprint(b[i])]
    differ += len(unequal)
    print(point, 'new', len(a), 'old', len(b), 'common', len(common), 'bitwise equal', len(common) - len(unequal),
          'failed new', sum(1 for r in a.values() if not r.get('ok')))
    if unequal:
        print('  differ:', unequal[:20])
    timed = [(r['wall_s'], dict(r['diag'])['steps']) for r in a.values() if r.get('ok') and 'wall_s' in r]
    if timed:
        walls = [w for w, _ in timed]
        steps = [s for _, s in timed]
        q = st.quantiles(walls, n=4) if len(walls) > 1 else walls * 3
        print('  wall median %.1f s (quartiles %.1f-%.1f), steps mean %.0f (%d-%d), ms/step median %.3f' % (
            st.median(walls), q[0], q[2], st.mean(steps), min(steps), max(steps),
            st.median([w / s * 1e3 for w, s in timed])))
sys.exit(1 if differ else 0)
