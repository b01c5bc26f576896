# Every section of a scenario (the scenario layer's tests read it; docs/scenario.md explains
# each key). The AGH peg (A) held 0.2 m beyond the Kuka 361's flange, its block (B) on a table.
robot:
  urdf: ../../robots/kuka361/kuka361.urdf
  base_link: base_link
  tip_link: tool0
  package_path: [../../robots]
part_a:
  mesh: ../../parts/agh_peg_hole/4gon_peg.stl
  scale: 0.001
  grasp: {position: [0, 0, 0.2], quaternion_wxyz: [1, 0, 0, 0]}
part_b:
  mesh: ../../parts/agh_peg_hole/4gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.9, 0.2, 0.35], quaternion_wxyz: [0, 0, 0, 1]}
obstacles:
  - name: table
    box: [1.0, 1.0, 0.05]
    pose:
      position: [0.9, 0.2, 0.325]
      quaternion_wxyz: [1, 0, 0, 0]
graph:
  generate:
    seeds:
      - {position: [0, 0, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
    auto_seeds: 4
verify: {start: 0, samples: 5, seed: 42, threads: 2, mode: parallel}
controller:
  contact_tolerance: 2e-5
  max_steps: 1000
  check_link_collisions: false
