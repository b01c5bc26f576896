#!/usr/bin/env bash
# End-to-end tests of the cfverify command line: documents, exit codes and error messages.
#   cli_test.sh CFVERIFY_BINARY DATA_DIR [--quick]
# Prints one line per check and closes with "N passed, N failed". --quick (the sanitizer build,
# where a verification runs 10 times slower) skips the checks that repeat a whole verification
# of a bundled scenario another check already ran: the second demo (--json) and the
# thread-count comparison (both run in the release suite).
set -u
bin=$1
data=$2
quick=0
if [ "${3:-}" = --quick ]; then quick=1; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0

# expect NAME EXIT_CODE_TEST PATTERN -- COMMAND...: runs COMMAND, checks its exit code
# ("0" or "nonzero") and that stdout+stderr matches the extended regex PATTERN.
expect() {
  local name=$1 want=$2 pattern=$3
  shift 4
  local out code
  out=$("$@" 2>&1)
  code=$?
  local ok=1
  if [ "$want" = 0 ] && [ "$code" -ne 0 ]; then ok=0; fi
  if [ "$want" = nonzero ] && [ "$code" -eq 0 ]; then ok=0; fi
  if ! grep -Eq -- "$pattern" <<<"$out"; then ok=0; fi
  if [ $ok = 1 ]; then
    passed=$((passed + 1))
    echo "PASS $name"
  else
    failed=$((failed + 1))
    echo "FAIL $name (exit $code; wanted $want and /$pattern/)"
    echo "$out" | head -20 | sed 's/^/    /'
  fi
}

peg=$data/parts/agh_peg_hole/4gon_peg.stl
block=$data/parts/agh_peg_hole/4gon_box_t5mm.stl

# mesh
expect mesh_cube_counts 0 '"vertices": 8' -- "$bin" mesh --in "$data/meshes/cube.stl" --json
expect mesh_block_genus 0 '"genus": 1' -- "$bin" mesh --in "$block" --scale 0.001 --json
expect mesh_text 0 'faces' -- "$bin" mesh --in "$data/meshes/cube.obj"
expect mesh_missing nonzero 'no such file' -- "$bin" mesh --in "$tmp/nothing.stl"
expect mesh_unknown_format nonzero "unknown mesh format '.xyz'" -- \
  "$bin" mesh --in "$data/meshes/bad/cube.xyz"
expect mesh_empty nonzero 'empty|no triangles' -- "$bin" mesh --in "$data/meshes/bad/empty.stl"
expect mesh_open nonzero 'open edge between vertices [0-9]+ and [0-9]+ at \(' -- \
  "$bin" mesh --in "$data/meshes/bad/cube_open.stl"
expect mesh_non_manifold nonzero 'non-manifold' -- \
  "$bin" mesh --in "$data/meshes/bad/two_cubes_sharing_edge.stl"
expect mesh_nan nonzero 'non-finite' -- "$bin" mesh --in "$data/meshes/bad/cube_nan.obj"
expect mesh_zero_scale nonzero 'scale must be a finite number > 0, got 0' -- \
  "$bin" mesh --in "$data/meshes/cube.stl" --scale 0
expect mesh_negative_scale nonzero 'scale must be a finite number > 0, got -2' -- \
  "$bin" mesh --in "$data/meshes/cube.stl" --scale -2
expect mesh_json_error nonzero '"error": *\{"code": *"file_not_found"' -- \
  "$bin" mesh --in "$tmp/nothing.stl" --json

# contacts (contract of docs/contacts.md)
expect contacts_wall_face_face 0 '"type": "face-face"' -- \
  "$bin" contacts --a "$peg" --scale-a 0.001 --b "$block" --scale-b 0.001 \
  --pose-a "0.0003536 0 0 1 0 0 0" --json
expect contacts_json_fields 0 '"penetrating": false' -- \
  "$bin" contacts --a "$peg" --scale-a 0.001 --b "$block" --scale-b 0.001 \
  --pose-a "0.0003536 0 0 1 0 0 0" --json
expect contacts_apart_distance 0 '"distance": 0.00(49|50)' -- \
  "$bin" contacts --a "$peg" --scale-a 0.001 --b "$block" --scale-b 0.001 \
  --pose-a "0 0 0.080 1 0 0 0" --json
expect contacts_penetrating 0 '"penetrating": true' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 0.09 1 0 0 0" --json
expect contacts_pose_b 0 'face-face' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 1.1 1 0 0 0" \
  --pose-b "0 0 1 1 0 0 0"
expect contacts_non_unit_quaternion nonzero 'pose-a: quaternion_wxyz .* has norm 2' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 0.1 2 0 0 0"
expect contacts_nan_pose nonzero 'non-finite' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "nan 0 0.1 1 0 0 0"
expect contacts_short_pose nonzero 'expected 7 numbers' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 0.1"
expect contacts_bad_box nonzero 'expected box:SX,SY,SZ' -- \
  "$bin" contacts --a box:0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 0.1 1 0 0 0"
expect contacts_negative_tolerance nonzero 'tolerance.*expected a finite number >= 0' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 0.1 1 0 0 0" \
  --tolerance -1
expect contacts_nan_tolerance nonzero 'tolerance.*expected a finite number >= 0' -- \
  "$bin" contacts --a box:0.1,0.1,0.1 --b box:1,1,0.1 --pose-a "0 0 0.1 1 0 0 0" \
  --tolerance nan
expect graph_negative_tolerance nonzero 'tolerance.*expected a finite number >= 0' -- \
  "$bin" graph --in "$data/graphs/test/good.json" --a box:0.1,0.1,0.1 --b box:1,1,0.1 \
  --tolerance -1
expect graph_scale_without_parts nonzero 'scale-a requires --a|requires' -- \
  "$bin" graph --in "$data/graphs/test/good.json" --scale-a 0.001
expect contacts_missing_option nonzero 'pose-a' -- "$bin" contacts --a box:1,1,1 --b box:1,1,1

# robot commands (docs/robot.md)
kuka=$data/robots/kuka361/kuka361.urdf
kr16=$data/robots/kuka_kr16_2/kr16_2.urdf
expect fk_kuka_home 0 '2\.265' -- "$bin" fk --urdf "$kuka" --q "0 0 0 0 0 0" --json
expect ik_reachable_has_solutions 0 '^ +-?[0-9]+\.[0-9]+,?$' -- \
  "$bin" ik --urdf "$kuka" --pose "0.5 0.3 1.2 0 1 0 0" --all --json
expect ik_unreachable_empty 0 '"solutions": \[\]' -- \
  "$bin" ik --urdf "$kuka" --pose "5 0 1 1 0 0 0" --all --json
expect robot_kr16_closed_form 0 'closed form' -- "$bin" robot --urdf "$kr16"
ur5e=$data/robots/ur5e/ur5e.urdf
panda=$data/robots/franka_panda/panda.urdf
expect robot_ur5e_parallel_axes 0 'three parallel middle axes' -- "$bin" robot --urdf "$ur5e"
expect robot_panda_redundant 0 '"kind": "redundant"' -- "$bin" robot --urdf "$panda" --json
# q = (0.4 -1.1 1.3 -0.9 1.2 0.5): 8 branches x 32 turn copies.
expect ik_ur5e_all 0 '^# 256 solution' -- "$bin" ik --urdf "$ur5e" --all --pose \
  "0.59019083926890337 0.43343706145084571 0.44689368240318683 0.21990605501061786 0.19527942135274526 0.40205461742755089 0.86709824078416264"
expect ik_panda_sampled 0 '"complete": false' -- "$bin" ik --urdf "$panda" --all --json --pose \
  "0.24163353958032616 0.38411508707751985 0.69005510792759095 -0.12877312977464314 0.99031936769625284 0.0494997271432739 -0.015323446951592564"
expect fk_wrong_count nonzero 'expected 6 joint values, got 5' -- \
  "$bin" fk --urdf "$kuka" --q "0 0 0 0 0"
expect fk_nan nonzero 'not finite' -- "$bin" fk --urdf "$kuka" --q "0 0 nan 0 0 0"
printf '<robot name="r"><link name="a"/>' >"$tmp/malformed.urdf"
expect urdf_malformed nonzero 'malformed.urdf' -- "$bin" robot --urdf "$tmp/malformed.urdf"
cat >"$tmp/missing_mesh.urdf" <<'URDF'
<robot name="r">
  <link name="a"><collision><geometry><mesh filename="nowhere.stl"/></geometry></collision></link>
  <link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
URDF
expect urdf_missing_mesh nonzero 'nowhere.stl' -- "$bin" robot --urdf "$tmp/missing_mesh.urdf"
expect urdf_no_chain nonzero 'link_6|chain|no_such_link' -- \
  "$bin" fk --urdf "$kuka" --tip no_such_link --q "0 0 0 0 0 0"

# demo: verifies the bundled scenarios, writes their result directories, says where
expect demo_runs 0 'output in' -- "$bin" demo -o "$tmp/demo"
expect demo_peg_result 0 'cfverify.result/1' -- cat "$tmp/demo/peg_in_hole/result.json"
expect demo_corner_result 0 'cfverify.result/1' -- cat "$tmp/demo/cube_in_corner/result.json"
expect demo_corner_blocked 0 "hits obstacle 'plate'" -- cat "$tmp/demo/cube_in_corner/result.json"
expect demo_viewer 0 'cfverify.viewer/1' -- grep -o -m1 'cfverify.viewer/1' "$tmp/demo/cube_in_corner/viewer.html"
expect demo_svg 0 '<svg' -- cat "$tmp/demo/cube_in_corner/graph.svg"
expect demo_no_temporaries 0 '^none$' -- bash -c "ls -A '$tmp/demo' '$tmp/demo/peg_in_hole' | grep -q '^\\.' || echo none"
if [ $quick = 0 ]; then
  expect demo_json 0 '"feasible_arcs"' -- "$bin" demo -o "$tmp/demo2" --json
fi
# generate: the graph of a scenario's parts, then validated against them by the graph command at the
# scenario's contact tolerance (controller.contact_tolerance: 2e-5)
full=$data/scenarios/test/full.yaml
expect generate_full 0 '"confirmed_arcs"' -- "$bin" generate "$full" -o "$tmp/g.json" --json
expect generate_then_validate 0 'free node' -- "$bin" graph --in "$tmp/g.json" --a "$peg" --scale-a 0.001 --b "$block" --scale-b 0.001 --tolerance 2e-5
expect generate_threads_identical 0 '^same$' -- bash -c "'$bin' generate '$full' -o '$tmp/g1.json' --threads 1 >/dev/null && '$bin' generate '$full' -o '$tmp/g2.json' --threads 2 >/dev/null && cmp -s '$tmp/g1.json' '$tmp/g2.json' && echo same"
expect generate_no_scenario nonzero 'no such scenario file' -- "$bin" generate "$tmp/none.yaml" -o "$tmp/g3.json"

# verify on the bundled corner scenario (generated; a plate blocks some states)
corner=$data/scenarios/cube_in_corner.yaml
expect verify_corner 0 '"reachable"' -- "$bin" verify "$corner" -o "$tmp/v" --json
expect verify_viewer 0 'cfverify.viewer/1' -- grep -o -m1 'cfverify.viewer/1' "$tmp/v/viewer.html"
expect verify_corner_csv 0 '^step,phase,' -- bash -c "head -n 1 '$tmp'/v/arcs/*.csv | sort -u"
if [ $quick = 0 ]; then
  expect verify_threads_identical 0 '^same$' -- bash -c "'$bin' verify '$corner' -o '$tmp/v1' --threads 1 2>/dev/null && '$bin' verify '$corner' -o '$tmp/v2' --threads 2 2>/dev/null && cmp -s '$tmp/v1/result.json' '$tmp/v2/result.json' && echo same"
fi
# --threads (and --samples) are checked alike by every command, before anything runs.
expect demo_threads_negative nonzero 'threads.*not in range' -- \
  "$bin" demo --threads -1 -o "$tmp/demo_threads"
expect demo_threads_negative_wrote_nothing 0 '^none$' -- \
  bash -c "test -e '$tmp/demo_threads' || echo none"
expect generate_threads_negative nonzero 'threads.*not in range' -- \
  "$bin" generate "$full" -o "$tmp/g_threads.json" --threads -1
expect verify_threads_negative nonzero 'threads.*not in range' -- \
  "$bin" verify "$corner" -o "$tmp/v_threads" --threads -1
expect verify_samples_negative nonzero 'samples.*not in range' -- \
  "$bin" verify "$corner" -o "$tmp/v_threads" --samples -1
expect relax_threads_negative_json nonzero '"code":"usage"' -- \
  "$bin" relax "$corner" --from 0 --to 1 --threads -1 --json
expect verify_no_scenario nonzero 'no such scenario file' -- "$bin" verify "$tmp/none.yaml" -o "$tmp/v3"
# relax on the hand-made corner graph, whose answers are known by construction (node 2 is blocked)
corner_handmade=$data/scenarios/test/cube_in_corner_handmade.yaml
expect relax_ok 0 'feasible' -- "$bin" relax "$corner_handmade" --from 0 --to 1 -o "$tmp/a.csv"
expect relax_csv 0 '^step,phase,' -- head -n 1 "$tmp/a.csv"
expect relax_reversed nonzero 'use --from 0 --to 1' -- "$bin" relax "$corner_handmade" --from 1 --to 0
expect relax_blocked nonzero 'infeasible' -- "$bin" relax "$corner_handmade" --from 0 --to 2
expect relax_strict 0 'feasible' -- "$bin" relax "$corner_handmade" --from 0 --to 1 --arc-check strict
expect relax_json_end 0 '"q_end"' -- "$bin" relax "$corner_handmade" --from 0 --to 1 --json
expect verify_arc_check_bad nonzero 'arc-check' -- "$bin" verify "$corner" -o "$tmp/v_bad" --arc-check loose
expect verify_configurations_zero nonzero 'configurations' -- "$bin" verify "$corner" -o "$tmp/v_bad" --configurations 0
expect demo_unwritable nonzero 'cannot create the folder' -- "$bin" demo -o /proc/cfverify-demo

# ---- plan: the assembly plan of the bundled peg (docs/plan.md) ----
pegs=$data/scenarios/peg_in_hole.yaml
expect plan_peg 0 '"format": "cfverify.plan/1"' -- "$bin" plan "$pegs" -o "$tmp/plan" --json
expect plan_files 0 '^ok$' -- bash -c "test -s '$tmp/plan/trajectory.csv' && test -s '$tmp/plan/joint_trajectory.yaml' && echo ok"
expect plan_csv_header 0 '^time,segment,q_' -- head -n 1 "$tmp/plan/trajectory.csv"
expect plan_ros_layout 0 'time_from_start: \{sec: [0-9]+, nanosec: [0-9]+\}' -- \
  tail -n 1 "$tmp/plan/joint_trajectory.yaml"
expect plan_goal_cf_not_in_graph nonzero 'plan.goal \(--goal\): no state of the graph has the CF \{face-face\(f2,f1\)\}' -- \
  "$bin" plan "$pegs" -o "$tmp/plan_bad" --goal '{face-face(f2,f1)}'
expect plan_threads_identical 0 '^same$' -- bash -c "'$bin' plan '$pegs' -o '$tmp/plan_t1' --threads 1 2>/dev/null && cmp -s '$tmp/plan/trajectory.csv' '$tmp/plan_t1/trajectory.csv' && cmp -s '$tmp/plan/plan.json' '$tmp/plan_t1/plan.json' && echo same"
expect plan_goal_unknown nonzero 'plan.goal \(--goal\): the graph has no state 999' -- \
  "$bin" plan "$pegs" -o "$tmp/plan_bad" --goal 999
expect plan_goal_unknown_code 0 '^8$' -- bash -c "'$bin' plan '$pegs' -o '$tmp/plan_bad' --goal 999 >/dev/null 2>&1; echo \$?"
expect plan_goal_bad_cf nonzero "--goal: expected a state id or a CF: .*'corner' is not a principal contact type" -- \
  "$bin" plan "$pegs" -o "$tmp/plan_bad" --goal '{corner(f1,f2)}'
expect plan_home_collision nonzero '"code": *"no_plan".*plan.home \(--home\): the home posture is not clear: ' -- \
  "$bin" plan "$pegs" -o "$tmp/plan_bad" --home '1.0 1.9 1.9 0 1.0 0' --json
expect plan_failure_writes_nothing 0 '^none$' -- bash -c "ls '$tmp/plan_bad' 2>/dev/null | grep -c . | sed 's/^0$/none/'"

# ---- graph: the contact state graph file (docs/graph.md) ----
graphs=$data/graphs/test
cube=box:0.1,0.1,0.1
slab=box:1,1,0.1
expect graph_summary 0 '4 nodes, 5 arcs' -- "$bin" graph --in "$graphs/good.json"
expect graph_cf_types 0 'face-face: 1, edge-face: 1, vertex-face: 1, free: 1' -- \
  "$bin" graph --in "$graphs/good.json"
expect graph_validated 0 'validated against the parts' -- \
  "$bin" graph --in "$graphs/good.json" --a "$cube" --b "$slab"
expect graph_json_dof 0 '"dof_source": "parts"' -- \
  "$bin" graph --in "$graphs/good.json" --a "$cube" --b "$slab" --json
expect graph_json_free_node 0 '"free_node": 3' -- "$bin" graph --in "$graphs/good.json" --json
expect graph_wrong_cf nonzero 'wrong_cf.json: node 1: its configuration gives \{edge-face\(e9,f3\)\} but the node says \{face-face\(f2,f3\)\}' -- \
  "$bin" graph --in "$graphs/wrong_cf.json" --a "$cube" --b "$slab"
expect graph_wrong_cf_json nonzero '"code": *"invalid_graph"' -- \
  "$bin" graph --in "$graphs/wrong_cf.json" --a "$cube" --b "$slab" --json
expect graph_reversed_arc nonzero 'arc 3 -> 0 is reversed' -- \
  "$bin" graph --in "$graphs/reversed_arc.json" --a "$cube" --b "$slab"
expect graph_unknown_element nonzero 'f99 .*does not exist in A' -- \
  "$bin" graph --in "$graphs/unknown_element.json" --a "$cube" --b "$slab"
expect graph_duplicate_cf_reported 0 'node 4 repeats node 0' -- \
  "$bin" graph --in "$graphs/duplicate_cf.json" --a "$cube" --b "$slab"
expect graph_dangling_arc nonzero 'arc 2 -> 9: no node has id 9' -- \
  "$bin" graph --in "$graphs/dangling_arc.json"
expect graph_duplicate_id nonzero 'node id 1 appears twice' -- \
  "$bin" graph --in "$graphs/duplicate_id.json"
expect graph_bad_element_name nonzero "'g1' is not an element name" -- \
  "$bin" graph --in "$graphs/bad_element_name.json"
expect graph_malformed_json nonzero '"code": *"parse_error"' -- \
  "$bin" graph --in "$graphs/malformed.json" --json
expect graph_missing_file nonzero 'no such file' -- "$bin" graph --in "$tmp/nothing.json"
expect graph_a_needs_b nonzero 'requires --b' -- "$bin" graph --in "$graphs/good.json" --a "$cube"
expect graph_writes_drawings 0 'wrote .*graph.svg' -- \
  "$bin" graph --in "$graphs/good.json" --a "$cube" --b "$slab" --dot "$tmp/graph.dot" \
  --svg "$tmp/graph.svg"
expect graph_dot_ranks 0 '\{rank=same; rank_0; n0;\}' -- cat "$tmp/graph.dot"
expect graph_svg_content 0 '<svg' -- cat "$tmp/graph.svg"
expect graph_svg_unwritable nonzero 'cannot create' -- \
  "$bin" graph --in "$graphs/good.json" --svg "$tmp/no/such/folder/graph.svg"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
