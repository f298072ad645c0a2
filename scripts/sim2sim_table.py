#!/usr/bin/env python3
"""The sim2sim table: each policy's success in ODE and in each MuJoCo run (scripts/sim2sim.sh's files), pooled over
its grids, with 95 % Wilson intervals and the difference in points. Usage: sim2sim_table.py OUT_DIR POLICY..."""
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
    return f'{100 * k / n:.0f} ({lo:.0f}-{hi:.0f}); {n}' if n else 'not run', (100 * k / n if n else None)


def main():
    out, policies = sys.argv[1], sys.argv[2:]
    tags = sorted({os.path.basename(p).rsplit('-', 1)[1][:-len('.rollout')]
                   for p in glob.glob(os.path.join(out, '*.rollout'))} - {'ode'})
    tags = ['mujoco'] + [t for t in tags if t != 'mujoco']
    print('| policy | grids | ODE | ' + ' | '.join(f'MuJoCo ({t})' for t in tags) + ' | ' +
          ' | '.join(f'{t} - ODE (points)' for t in tags) + ' |')
    print('|' + '---|' * (3 + 2 * len(tags)))
    for policy in policies:
        files = sorted(glob.glob(os.path.join(out, f'{policy}-*-ode.rollout')))
        grids = [os.path.basename(f)[len(policy) + 1:-len('-ode.rollout')] for f in files]
        ode = [w for f in files for w in outcomes(f)]
        text, p_ode = cell(ode)
        row, diffs = [text], []
        for t in tags:
            mj = []
            complete = True
            for g in grids:
                f = os.path.join(out, f'{policy}-{g}-{t}.rollout')
                if os.path.exists(f):
                    mj += outcomes(f)
                else:
                    complete = False
            text, p = cell(mj) if complete else ('not run', None)
            row.append(text)
            diffs.append(f'{p - p_ode:+.0f}' if p is not None and p_ode is not None else '')
        kinds = 'all seven' if len(grids) == 7 else ', '.join(grids)
        print(f'| {policy} | {kinds} | ' + ' | '.join(row) + ' | ' + ' | '.join(diffs) + ' |')


if __name__ == '__main__':
    main()
