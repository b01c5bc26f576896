# The AGH square peg (A) held at its top end by a UR5e (tool0; closed-form IK of the UR family,
# docs/robot.md), its block (B) on a table 0.47 m in front of the robot's base. The graph is
# generated from the peg_in_hole seeds. Measured (cfverify verify, 1 thread): 36 of 36 states
# feasible, 124 of 124 transitions, every state reachable.
robot:
  urdf: ../robots/ur5e/ur5e.urdf
  package_path: [../robots/ur5e]
part_a:
  mesh: ../parts/agh_peg_hole/4gon_peg.stl
  scale: 0.001
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}
part_b:
  mesh: ../parts/agh_peg_hole/4gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.45, 0.15, 0.1], quaternion_wxyz: [1, 0, 0, 0]}
obstacles:
  - name: table
    box: [0.6, 0.6, 0.05]
    pose: {position: [0.45, 0.15, 0.05], quaternion_wxyz: [1, 0, 0, 0]}
    moves_with_b: true
graph:
  generate:
    seeds:
      - {position: [0.00035359955, 0, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
      - {position: [0.00035359955, 0.00035359955, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
      - {position: [0.025, 0, 0.075], quaternion_wxyz: [1, 0, 0, 0]}
verify: {samples: 5, seed: 1, mode: traversal}
