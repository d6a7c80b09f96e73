#!/usr/bin/env python3
"""Measures the drop-in retargeting targets (docs/notes/retarget.md): walks of other people and rigs onto
the CMU skeleton, CMU walks onto CC_Base and Bandai Namco, and a same-rig body, with `ik` and `vt` (and
`copy` for reference); every output judged from the written file by `vtmotion score --json --time-offset 0`,
the solver's count of frames without convergence from `--summary`. Prints one Markdown row per case.

usage: tools/retarget_drop_in.py VTMOTION SHARED_DATA PROJECT_DIR OUT_DIR [--jobs N]
"""
import concurrent.futures, json, os, subprocess, sys

vt, data, project, out = sys.argv[1:5]
jobs = int(sys.argv[sys.argv.index('--jobs') + 1]) if '--jobs' in sys.argv else 2
os.makedirs(out, exist_ok=True)
cmu = os.path.join(project, 'examples', '02_01.bvh')
cases = [  # (label, source, target options, kind)
    ('walk 02_01 -> knee shift (same rig)', 'cmu-mb/02_01.bvh', ['--scale', 'thigh=1.4,shin=0.8'], 'same'),
    ('walk 07_01 (another person) -> CMU 02', 'cmu-mb/07_01.bvh', ['--target', cmu], 'same'),
    ('Xia walk -> CMU', 'other-rigs/Xia_normal.bvh', ['--target', cmu], 'same'),
    ('Bandai Namco walk -> CMU', 'bandai-namco/dataset-1_walk_normal_001.bvh', ['--target', cmu], 'cross'),
    ('Mixamo clip -> CMU', 'other-rigs/test_freebvh.bvh', ['--target', cmu], 'cross'),
    ('walk 02_01 -> CC_Base', 'cmu-mb/02_01.bvh', ['--target', os.path.join(data, 'cmu-ccbase/002_01.bvh')], 'cross'),
    ('walk 05_01 -> CC_Base', 'cmu-mb/05_01.bvh', ['--target', os.path.join(data, 'cmu-ccbase/002_01.bvh')], 'cross'),
    ('walk 02_01 -> Bandai Namco', 'cmu-mb/02_01.bvh',
     ['--target', os.path.join(data, 'bandai-namco/dataset-1_walk_normal_001.bvh')], 'cross'),
    ('walk 05_01 -> Bandai Namco', 'cmu-mb/05_01.bvh',
     ['--target', os.path.join(data, 'bandai-namco/dataset-1_walk_normal_001.bvh')], 'cross'),
]
methods = ['copy', 'ik', 'vt']


def one(case, method):
    label, rel, target, kind = case
    name = label.split(' ->')[0].replace(' ', '_').replace('(', '').replace(')', '') + '_' + \
        label.split('-> ')[1].replace(' ', '_').replace('(', '').replace(')', '') + '_' + method
    bvh, summ = os.path.join(out, name + '.bvh'), os.path.join(out, name + '.summary.json')
    src = os.path.join(data, rel)
    run = subprocess.run([vt, 'retarget', src, '-o', bvh, '--method', method, '--summary', summ] + target,
                         capture_output=True, text=True)
    if run.returncode != 0:
        return case, method, None, None, run.stderr.strip()
    score = subprocess.run([vt, 'score', src, bvh, '--json', '--time-offset', '0'], check=True, capture_output=True,
                           text=True).stdout
    return case, method, json.loads(score), json.load(open(summ)), run.stderr.strip()


def fid(s, group):
    for g in s['pose_fidelity']:
        if g['group'] == group:
            return g['mean_deg']
    return None


def cell(v, d):
    return '-' if v is None else f'{v:.{d}f}'


tasks = [(c, m) for c in cases for m in methods]
with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
    results = list(ex.map(lambda t: one(*t), tasks))

print('| case | method | drift mean / max (L) | contact speed (H/s) | max penetration (H) | floor offset (H) | '
      'thigh / shin / foot / upper arm / forearm / hand / spine (deg) | jerk ratio | frames not converged |')
print('|---|---|---|---:|---:|---:|---|---:|---:|')
for case, method, s, summ, err in results:
    if s is None:
        print(f'| {case[0]} | {method} | failed: {err} |||||||')
        continue
    p = s['output_plant']
    groups = ['thigh', 'shin', 'foot', 'upper arm', 'forearm', 'hand', 'spine']
    print(f"| {case[0]} | {method} | {cell(p['drift_mean_L'], 4)} / {cell(p['drift_max_L'], 4)} | "
          f"{cell(p['sliding_mean_H_per_s'], 4)} | {cell(s['floor']['penetration_max_H'], 4)} | "
          f"{cell(s['floor']['offset_H'], 4)} | {' / '.join(cell(fid(s, g), 2) for g in groups)} | "
          f"{cell(s['jerk']['ratio'], 2)} | {summ.get('unconverged_frames', 0)} of {summ['frames']} |")
