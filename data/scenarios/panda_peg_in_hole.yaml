# The AGH square peg (A) held at its top end by a Franka Panda (panda_link8, the flange; a
# sampled IK set of its 7 joints, docs/robot.md), its block (B) on a table 0.5 m in front of the
# robot's base. The graph is generated from the peg_in_hole seeds. Measured (cfverify verify,
# 1 or 2 threads): 36 of 36 states feasible, 124 of 124 transitions, every state reachable; 34 of
# the 36 joins of the reachability search end with a self-motion (docs/verification.md).
robot:
  urdf: ../robots/franka_panda/panda.urdf
  package_path: [../robots/franka_panda]
part_a:
  mesh: ../parts/agh_peg_hole/4gon_peg.stl
  scale: 0.001
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}
part_b:
  mesh: ../parts/agh_peg_hole/4gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.5, 0.0, 0.1], quaternion_wxyz: [1, 0, 0, 0]}
obstacles:
  - name: table
    box: [0.6, 0.6, 0.05]
    pose: {position: [0.5, 0.0, 0.05], quaternion_wxyz: [1, 0, 0, 0]}
    moves_with_b: true
graph:
  generate:
    seeds:
      - {position: [0.00035359955, 0, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
      - {position: [0.00035359955, 0.00035359955, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
      - {position: [0.025, 0, 0.075], quaternion_wxyz: [1, 0, 0, 0]}
verify: {samples: 5, seed: 1, mode: traversal}
