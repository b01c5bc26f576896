#!/usr/bin/env python3
"""Writes the hand-made graphs of the test scenarios (docs/verification.md, "The bundled
scenarios"): each node's configuration computed from the parts' dimensions, its CF taken from
`cfverify contacts` at that configuration and checked against the CF types intended.

    data/scenarios/test/make_handmade_graphs.py path/to/cfverify
"""
import json, math, os, subprocess, sys
B = sys.argv[1]
D = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the data folder

def quat_mul(a, b):
    w1,x1,y1,z1 = a; w2,x2,y2,z2 = b
    return [w1*w2-x1*x2-y1*y2-z1*z2, w1*x2+x1*w2+y1*z2-z1*y2, w1*y2-x1*z2+y1*w2+z1*x2, w1*z2+x1*y2-y1*x2+z1*w2]
def quat_axis(axis, ang):
    n = math.sqrt(sum(c*c for c in axis)); s = math.sin(ang/2)
    return [math.cos(ang/2)] + [c/n*s for c in axis]
def rotate(q, v):
    p = [0]+list(v); qc = [q[0],-q[1],-q[2],-q[3]]
    r = quat_mul(quat_mul(q,p),qc); return r[1:]
def rotated_about(pose, pivot, axis, ang):
    p, q = pose; r = quat_axis(axis, ang)
    d = [p[i]-pivot[i] for i in range(3)]; d = rotate(r, d)
    return ([pivot[i]+d[i] for i in range(3)], quat_mul(r, q))

def contacts(a, sa, b, sb, pose):
    p, q = pose
    txt = " ".join(repr(x) for x in p + q)
    out = subprocess.run([B, "contacts", "--a", a, "--scale-a", str(sa), "--b", b, "--scale-b", str(sb), "--pose-a", txt, "--json"], capture_output=True, text=True, check=True).stdout
    return json.loads(out)

def graph(a, sa, b, sb, nodes, arcs, expect):
    out = {"format": "cfverify.graph/1", "nodes": [], "arcs": [{"from": f, "to": t} for f, t in arcs]}
    for i, pose in enumerate(nodes):
        d = contacts(a, sa, b, sb, pose)
        assert not d["penetrating"], (i, d)
        types = sorted(pc["type"] for pc in d["pcs"])
        assert types == sorted(expect[i]), (i, types, expect[i])
        out["nodes"].append({"id": i, "cf": d["pcs"], "config": {"position": pose[0], "quaternion_wxyz": pose[1]}})
        print(i, d["pcs"], file=sys.stderr)
    return out

I = [1.0, 0.0, 0.0, 0.0]
# (1) The AGH square peg and its block.
peg = D + "/parts/agh_peg_hole/4gon_peg.stl"; block = D + "/parts/agh_peg_hole/4gon_box_t5mm.stl"
clearance = 0.01449569988 - 0.01414210033
n2 = ([0.025, 0.0, 0.075], I)
nodes = [([clearance, 0.0, 0.03], I), ([0.0, 0.0, 0.1], I), n2,
         rotated_about(n2, [0.03, 0.0, 0.025], [0, 1, 0], 5 * math.pi / 180)]
g = graph(peg, 0.001, block, 0.001, nodes, [(0, 1), (2, 3), (3, 1)],
          [["face-face"], [], ["face-face"], ["face-edge"]])
json.dump(g, open(D + "/scenarios/test/peg_in_hole.handmade-graph.json", "w"), indent=2)

# (2) The 10 cm cube in the corner, tool pointing down (A turned by pi about x).
R = [0.0, 1.0, 0.0, 0.0]
cube = "box:0.1,0.1,0.1"; corner = D + "/meshes/corner_block.obj"
centres = [[0.05, 0.05, 0.05], [0.05, 0.052, 0.05], [0.052, 0.05, 0.05], [0.06, 0.06, 0.05],
           [0.06, 0.06, 0.085], [0.05, 0.06, 0.085], [0.06, 0.05, 0.085]]
nodes = [(c, R) for c in centres]
arcs = [(0, 1), (0, 2), (1, 3), (2, 3), (1, 5), (2, 6), (3, 4), (5, 4), (6, 4)]
g = graph(cube, 1, corner, 1, nodes, arcs,
          [["face-face"] * 3, ["face-face"] * 2, ["face-face"] * 2, ["face-face"], [], ["face-face"], ["face-face"]])
json.dump(g, open(D + "/scenarios/test/cube_in_corner.handmade-graph.json", "w"), indent=2)
