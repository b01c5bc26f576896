# The placement sweep's tests (python/tests/test_sweep.py): the AGH square peg held by the Kuka
# 361 above its block on a table that carries the block; a small graph (one seed, against a wall
# of the hole) verified without sampling, and a plan to that seed's state.
robot:
  urdf: ../../robots/kuka361/kuka361.urdf
part_a:
  mesh: ../../parts/agh_peg_hole/4gon_peg.stl
  scale: 0.001
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}
part_b:
  mesh: ../../parts/agh_peg_hole/4gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.1, 0.8, 0.55], quaternion_wxyz: [1, 0, 0, 0]}
obstacles:
  - name: table
    box: [0.8, 0.8, 0.05]
    pose: {position: [0.1, 0.8, 0.5], quaternion_wxyz: [1, 0, 0, 0]}
    moves_with_b: true
graph:
  generate:
    seeds:
      - {position: [0.00035359955, 0, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
verify: {samples: 1, seed: 1, mode: traversal, configurations: 2, arc_attempts: 2}
plan:
  home: [1.0, 0.3, 1.2, 0, 1.0, 0]
  goal: '{face-face(f5,f8)}'
  max_acceleration: 2.0
