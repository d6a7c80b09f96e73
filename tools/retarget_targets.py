#!/usr/bin/env python3
"""Measures the retargeting targets: every body x motion x method retargeted with `vtmotion retarget` and
judged from the written files with `vtmotion score --json`. Prints a Markdown table per body (mean over the
motions; max for penetration and |floor offset|).

usage: tools/retarget_targets.py VTMOTION SHARED_DATA OUT_DIR [--jobs N]
"""
import concurrent.futures, json, os, subprocess, sys

vt, data, out = sys.argv[1], sys.argv[2], sys.argv[3]
jobs = int(sys.argv[sys.argv.index('--jobs') + 1]) if '--jobs' in sys.argv else 2
os.makedirs(out, exist_ok=True)
motions = {'walk 02_01': 'cmu-mb/02_01.bvh', 'walk 05_01': 'cmu-mb/05_01.bvh', 'jump 02_04': 'cmu-mb/02_04.bvh'}
bodies = {
    'uniform 0.8': ['--scale', 'all=0.8'], 'uniform 1.25': ['--scale', 'all=1.25'],
    'long legs': ['--scale', 'thigh=1.35,shin=1.35'], 'short arms': ['--scale', 'arms=0.7'],
    'child': ['--scale', 'head=1.3,legs=0.75,arms=0.8,spine=0.8'],
    'big torso': ['--scale', 'spine=1.4,shoulders=1.3,hips=1.3'], 'knee shift': ['--scale', 'thigh=1.4,shin=0.8'],
    'other subject (07)': ['--target', os.path.join(data, 'cmu-mb/07_01.bvh')],
    'CC_Base': ['--target', os.path.join(data, 'cmu-ccbase/002_01.bvh')],
    'Bandai Namco': ['--target', os.path.join(data, 'bandai-namco/dataset-1_bow_proud_001.bvh')],
    'short arms, hands absolute': ['--scale', 'arms=0.7', '--hands', 'absolute'],
}
methods = ['copy', 'ik', 'vt']


def one(body, motion, method):
    name = f"{body}_{motion}_{method}".replace(' ', '_').replace(',', '').replace('(', '').replace(')', '')
    bvh, summ = os.path.join(out, name + '.bvh'), os.path.join(out, name + '.summary.json')
    src = os.path.join(data, motions[motion])
    subprocess.run([vt, 'retarget', src, '-o', bvh, '--method', method, '--summary', summ] + bodies[body],
                   check=True, capture_output=True)
    score = subprocess.run([vt, 'score', src, bvh, '--json', '--time-offset', '0'], check=True, capture_output=True,
                           text=True).stdout
    return body, motion, method, json.loads(score), json.load(open(summ))


tasks = [(b, m, k) for b in bodies for m in motions for k in methods]
results = []
with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
    for r in ex.map(lambda t: one(*t), tasks):
        results.append(r)


def fid(s, group):
    for g in s['pose_fidelity']:
        if g['group'] == group:
            return g['mean_deg']
    return float('nan')


def newly(s):
    o = s.get('outside') or []
    return 100 * o[0]['newly_outside_share'] if o else float('nan')


print('| body | method | drift (L) | sliding (H/s) | max penetration (H) | max abs floor offset (H) | thigh | shin | upper arm | forearm | jerk ratio | newly outside | outside (source -> output) |')
print('|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
for body in bodies:
    for method in methods:
        rs = [r for r in results if r[0] == body and r[2] == method]
        mean = lambda f: sum(f(r[3]) for r in rs) / len(rs)
        row = [body, method, f"{mean(lambda s: s['output_plant']['drift_mean_L']):.4f}",
               f"{mean(lambda s: s['output_plant']['sliding_mean_H_per_s']):.4f}",
               f"{max(r[3]['floor']['penetration_max_H'] for r in rs):.4f}",
               f"{max(abs(r[3]['floor']['offset_H']) for r in rs):.4f}"]
        row += [f"{mean(lambda s, g=g: fid(s, g)):.2f}" for g in ['thigh', 'shin', 'upper arm', 'forearm']]
        row += [f"{mean(lambda s: s['jerk']['ratio']):.2f}", f"{mean(newly):.2f}%"]
        so = sum(r[4].get('outside_share_source', 0) for r in rs) / len(rs)
        oo = sum(r[4].get('outside_share_output', 0) for r in rs) / len(rs)
        row += [f"{100 * so:.2f}% -> {100 * oo:.2f}%"]
        print('| ' + ' | '.join(row) + ' |')
fps = [r[4]['frames_per_second'] for r in results if r[2] == 'vt']
print(f"\nvt solve speed over these runs (wall clock, {jobs} jobs in parallel on a shared machine): "
      f"median {sorted(fps)[len(fps) // 2]:.0f} frames/s")
