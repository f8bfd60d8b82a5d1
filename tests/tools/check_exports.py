#!/usr/bin/env python3
"""Reads Gebaar's BVH and .pose exports with independent readers (PyPI `bvhio` and
`pose-format`) and compares joint world positions with Gebaar's own (`gebaar poses --json
--world`).  Usage: check_exports.py POSES.json OUT.bvh OUT.pose.  Exit 0 when every compared
position agrees within 0.5 mm, 1 otherwise, 3 when a reader is not installed."""
import json
import sys

try:
    import bvhio
    from pose_format import Pose
except ImportError as e:
    print(f"SKIPPED: {e}", file=sys.stderr)
    sys.exit(3)

TOL = 5e-4
poses_json, bvh_path, pose_path = sys.argv[1:4]
ours = json.load(open(poses_json))
frames = ours["frames"]
picks = sorted({0, len(frames) // 3, len(frames) // 2, len(frames) - 1})
failures = 0
compared = 0

root = bvhio.readAsHierarchy(bvh_path)
by_name = {j.Name: j for j, _, _ in root.layout()}
bvh_frames = len(root.Keyframes)
if bvh_frames != len(frames):
    print(f"{bvh_path}: {bvh_frames} frames, expected {len(frames)}")
    failures += 1
for f in picks:
    root.loadPose(f)
    for name, j in frames[f]["joints"].items():
        if name not in by_name:
            print(f"{bvh_path}: joint {name} missing")
            failures += 1
            continue
        p = by_name[name].PositionWorld
        d = max(abs(p.x - j["position"][0]), abs(p.y - j["position"][1]), abs(p.z - j["position"][2]))
        compared += 1
        if d > TOL:
            print(f"{bvh_path}: frame {f} {name}: bvhio {tuple(p)} vs gebaar {j['position']} ({d * 1000:.2f} mm)")
            failures += 1

pose = Pose.read(open(pose_path, "rb").read())
names = [p for c in pose.header.components for p in c.points]
data = pose.body.data
if data.shape[0] != len(frames) or data.shape[1] != 1 or data.shape[3] != 3:
    print(f"{pose_path}: data shape {data.shape}, expected ({len(frames)}, 1, N, 3)")
    failures += 1
if round(float(pose.body.fps)) != round(ours["fps"]):
    print(f"{pose_path}: fps {pose.body.fps}, expected {ours['fps']}")
    failures += 1
if float(pose.body.confidence.min()) != 1.0:
    print(f"{pose_path}: confidence below 1")
    failures += 1
for f in picks:
    for name, j in frames[f]["joints"].items():
        if name not in names:
            continue  # .pose holds body and hand joints only where the avatar has them
        k = names.index(name)
        p = data[f, 0, k]
        d = max(abs(float(p[i]) - j["position"][i]) for i in range(3))
        compared += 1
        if d > TOL:
            print(f"{pose_path}: frame {f} {name}: pose-format {list(p)} vs gebaar {j['position']} ({d * 1000:.2f} mm)")
            failures += 1

print(f"{compared} positions compared, {failures} failures")
sys.exit(1 if failures or compared == 0 else 0)
