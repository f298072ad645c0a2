#!/usr/bin/env python3
"""The sim2sim tables: each policy's success in ODE and in MuJoCo (scripts/sim2sim.sh's files), pooled over its
grids, with 95 % Wilson intervals and the difference in points; then MuJoCo with each other setting tried (a tag).
Usage: sim2sim_table.py OUT_DIR POLICY..."""
import glob
import math
import os
import sys

import msgpack


def wilson(k, n, z=1.96):
    """The 95 % Wilson interval of k successes in n, in %."""
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * max(0.0, c - h), 100 * min(1.0, c + h))


def outcomes(path):
    """Success (True/False) of every episode record in a rollout stream."""
    out = []
    with open(path, 'rb') as f:
        for i, r in enumerate(msgpack.Unpacker(f, raw=False, strict_map_key=False)):
            if i > 0 and isinstance(r, dict) and r.get('kind') == 'episode':
                out.append(bool(r['success']))
    return out


def cell(wins):
    k, n = sum(wins), len(wins)
    lo, hi = wilson(k, n)
    if not n:
        return 'not run', None
    return f'{100 * k / n:.0f} ({lo:.0f}-{hi:.0f}); {n}', 100 * k / n


def main():
    out, policies = sys.argv[1], sys.argv[2:]
    # A run's files are POLICY-GRID-TAG.rollout: its tag is what follows a policy's ODE file's POLICY-GRID-.
    found = set()
    for policy in policies:
        for f in glob.glob(os.path.join(out, f'{policy}-*-ode.rollout')):
            stem = os.path.basename(f)[:-len('ode.rollout')]
            found |= {os.path.basename(g)[len(stem):-len('.rollout')]
                      for g in glob.glob(os.path.join(out, stem + '*.rollout'))}
    tags = ['mujoco'] + sorted(found - {'ode', 'mujoco'})
    rows = {}
    for policy in policies:
        files = sorted(glob.glob(os.path.join(out, f'{policy}-*-ode.rollout')))
        grids = [os.path.basename(f)[len(policy) + 1:-len('-ode.rollout')] for f in files]
        runs = {'ode': [w for f in files for w in outcomes(f)]}
        for t in tags:
            paths = [os.path.join(out, f'{policy}-{g}-{t}.rollout') for g in grids]
            if grids and all(os.path.exists(f) for f in paths):
                runs[t] = [w for f in paths for w in outcomes(f)]
        rows[policy] = ('all seven' if len(grids) == 7 else ', '.join(grids), runs)

    # The table: ODE beside MuJoCo with its default settings, every policy.
    print('| policy | grids | ODE | MuJoCo | MuJoCo - ODE (points) |')
    print('|---|---|---|---|---|')
    for policy, (kinds, runs) in rows.items():
        ode, p_ode = cell(runs['ode'])
        mj, p_mj = cell(runs.get('mujoco', []))
        diff = f'{p_mj - p_ode:+.0f}' if p_mj is not None and p_ode is not None else ''
        print(f'| {policy} | {kinds} | {ode} | {mj} | {diff} |')
    # The candidate causes: MuJoCo with one setting changed, on the policies that were run with it.
    variants = [t for t in tags if t != 'mujoco' and any(t in r for _, r in rows.values())]
    if not variants:
        return
    print()
    print('| policy | ODE | MuJoCo | ' + ' | '.join(f'MuJoCo, {t}' for t in variants) + ' |')
    print('|' + '---|' * (3 + len(variants)))
    for policy, (kinds, runs) in rows.items():
        if not any(t in runs for t in variants):
            continue
        p_ode = cell(runs['ode'])[1]
        texts = []
        for t in ['ode', 'mujoco'] + variants:
            text, p = cell(runs.get(t, []))
            if t != 'ode' and p is not None:
                text += f'; {p - p_ode:+.0f}'
            texts.append(text)
        print(f'| {policy} | ' + ' | '.join(texts) + ' |')


if __name__ == '__main__':
    main()
