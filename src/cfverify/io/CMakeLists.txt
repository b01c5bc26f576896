cfverify_add_library(io
  SOURCES atomic_file.cc
  PUBLIC_DEPS cfverify::common)

cfverify_add_test(cfverify_io_test
  SOURCES atomic_file_test.cc
  DEPS cfverify::io)
