# The control layer: the virtual compliant controller and compliant relaxation motions
# (docs/control.md).
cfverify_add_library(control
  SOURCES params.cc springs.cc controller.cc relaxation.cc free_path.cc self_motion.cc
  PUBLIC_DEPS cfverify::contact cfverify::robot cfverify::geometry cfverify::common)

cfverify_add_test(cfverify_control_test
  SOURCES springs_test.cc controller_test.cc relaxation_test.cc free_path_test.cc
          self_motion_test.cc adaptive_steps_test.cc null_space_test.cc
  DEPS cfverify::control)

# Proves that a controller step allocates no memory, by counting every malloc of the process
# (its own executable: it replaces malloc). Skipped under AddressSanitizer, which owns malloc.
cfverify_add_test(cfverify_control_noalloc_test
  SOURCES noalloc_test.cc $<TARGET_OBJECTS:cfverify_malloc_counter>
  DEPS cfverify::control)
